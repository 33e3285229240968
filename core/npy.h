#pragma once

// Reader and writer for NumPy .npy files holding float32 or float64 arrays.
// The trajectory vocabularies (e.g. 8192 x 40 x 3) ship as .npy, so this
// covers exactly that: little-endian '<f4' / '<f8', C order, formats 1.0-3.0.
// Every bad input throws InputError (core/error.h) with where = the path.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace gtrs::core {

struct NpyArray {
  std::vector<std::size_t> shape;  // () for a 0-d array, which holds one value
  std::vector<double> data;        // C order, converted to double whatever the stored dtype
  std::string dtype;               // as stored: "<f4" or "<f8"
};

// Reads NumPy format 1.0, 2.0 and 3.0 files. Accepts only little-endian
// float32 ('<f4') and float64 ('<f8') with fortran_order False, and a payload
// of exactly prod(shape) items (no missing and no trailing bytes). Non-finite
// values are returned as stored; checking them is the caller's business.
NpyArray ReadNpy(const std::string& path);

// What a .npy header says.
struct NpyHeader {
  std::vector<std::size_t> shape;
  std::string dtype;  // "<f4" or "<f8"
};

// The same checks as ReadNpy, but the values go to `visit` in C order,
// converted to double, a chunk of whole rows of the last axis at a time,
// for readers that keep them in their own layout without a second copy of
// the array. `on_header` sees the header first and may throw to refuse it.
void VisitNpy(const std::string& path, const std::function<void(const NpyHeader&)>& on_header,
              const std::function<void(const double* values, std::size_t n)>& visit);

// Writes format 1.0 with the header NumPy's np.save would write (padded with
// spaces to a multiple of 64 bytes; format 2.0 only for a shape whose header
// exceeds 1.0's 65535-byte limit, as NumPy does), so the file is byte-identical to
// np.save(path, np.asarray(data, dtype).reshape(shape)). as_float32 rounds each
// value to float32. Throws InputError if prod(shape) != data.size() or the
// file cannot be written.
void WriteNpy(const std::string& path, const std::vector<std::size_t>& shape,
              const std::vector<double>& data, bool as_float32);
void WriteNpy(const std::string& path, const std::vector<std::size_t>& shape,
              const std::vector<float>& data);

// "(8192, 40, 3)", "(5,)", "()": the shape as Python prints a tuple, used in
// messages.
std::string FormatShape(const std::vector<std::size_t>& shape);

}  // namespace gtrs::core
