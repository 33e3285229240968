#include "core/npy.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/support/test_support.h"

#ifndef GTRS_TEST_FIXTURES
#error "GTRS_TEST_FIXTURES must be defined as the absolute path of tests/fixtures"
#endif

namespace gtrs::core {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<unsigned char>;
using Shape = std::vector<std::size_t>;

std::string Fixture(const std::string& name) {
  return std::string(GTRS_TEST_FIXTURES) + "/npy/" + name;
}

Bytes ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

// A .npy file with a hand-written header dict, for parser cases NumPy itself
// never writes. The header is not padded: alignment is a convention only.
Bytes MakeNpy(const std::string& dict, const Bytes& payload, int major = 1) {
  Bytes out = {0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<unsigned char>(major), 0};
  const std::size_t len = dict.size();
  const int len_bytes = major == 1 ? 2 : 4;
  for (int i = 0; i < len_bytes; ++i) out.push_back(static_cast<unsigned char>(len >> (8 * i)));
  out.insert(out.end(), dict.begin(), dict.end());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

Bytes FloatPayload(const std::vector<float>& values) {
  Bytes out(values.size() * sizeof(float));
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

using gtrs::testing::ExpectInputError;

void ExpectReadError(const std::string& path, const std::vector<std::string>& fragments) {
  ExpectInputError([&] { ReadNpy(path); }, path, fragments);
}

class NpyTest : public gtrs::testing::TempDirTest {
 protected:
  // Writes bytes to a temp file and returns its path.
  std::string TempFile(const std::string& name, const Bytes& bytes) const {
    const std::string path = Temp(name);
    WriteBytes(path, bytes);
    return path;
  }
};

// --- Files written by NumPy (tools/make_npy_fixtures.py) ---------------------

TEST_F(NpyTest, ReadsFloat32) {
  const NpyArray a = ReadNpy(Fixture("f32_4x40x3.npy"));
  EXPECT_EQ(a.dtype, "<f4");
  EXPECT_EQ(a.shape, (Shape{4, 40, 3}));
  ASSERT_EQ(a.data.size(), 480u);
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    ASSERT_EQ(a.data[i], (static_cast<double>(i) - 240.0) * 0.125) << i;
  }
}

TEST_F(NpyTest, VisitGivesWholeRowsInOrderAfterTheHeader) {
  // Larger than one chunk, rows of 3 and of 7, both dtypes: every chunk
  // holds whole rows, and together they are ReadNpy's values.
  for (const bool f32 : {true, false}) {
    for (const std::size_t row : {std::size_t{3}, std::size_t{7}}) {
      const Shape shape{5, 1000, row};
      std::vector<double> values(5 * 1000 * row);
      for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.5 * static_cast<double>(i);
      const std::string path = Temp("visit.npy");
      WriteNpy(path, shape, values, f32);
      std::vector<double> seen;
      int chunks = 0;
      bool header_first = false;
      VisitNpy(
          path,
          [&](const NpyHeader& h) {
            header_first = seen.empty();
            EXPECT_EQ(h.shape, shape);
            EXPECT_EQ(h.dtype, f32 ? "<f4" : "<f8");
          },
          [&](const double* v, std::size_t n) {
            EXPECT_EQ(n % row, 0u);
            seen.insert(seen.end(), v, v + n);
            ++chunks;
          });
      EXPECT_TRUE(header_first);
      EXPECT_GT(chunks, 1);
      EXPECT_EQ(seen, values);
      EXPECT_EQ(seen, ReadNpy(path).data);
    }
  }
  // A header refused by the caller: no values are visited.
  const std::string path = Temp("refused.npy");
  WriteNpy(path, {2, 3}, std::vector<double>(6, 1.0), false);
  int visited = 0;
  EXPECT_THROW(VisitNpy(
                   path, [](const NpyHeader&) { throw InputError("x", "refused"); },
                   [&](const double*, std::size_t) { ++visited; }),
               InputError);
  EXPECT_EQ(visited, 0);
}

TEST_F(NpyTest, ReadsFloat64AtFullPrecision) {
  const NpyArray a = ReadNpy(Fixture("f64_2x8x3.npy"));
  EXPECT_EQ(a.dtype, "<f8");
  EXPECT_EQ(a.shape, (Shape{2, 8, 3}));
  ASSERT_EQ(a.data.size(), 48u);
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    ASSERT_EQ(a.data[i], static_cast<double>(i) / 3.0 - 5.0) << i;
  }
}

TEST_F(NpyTest, ReadsFormat2And3) {
  for (const auto& [name, dtype] :
       {std::pair<std::string, std::string>{"f32_3x2_v2.npy", "<f4"}, {"f64_3x2_v3.npy", "<f8"}}) {
    SCOPED_TRACE(name);
    const NpyArray a = ReadNpy(Fixture(name));
    EXPECT_EQ(a.dtype, dtype);
    EXPECT_EQ(a.shape, (Shape{3, 2}));
    EXPECT_EQ(a.data, (std::vector<double>{0.5, 1.5, 2.5, 3.5, 4.5, 5.5}));
  }
}

TEST_F(NpyTest, ReadsOneDimensionalAndPassesNonFiniteThrough) {
  const NpyArray a = ReadNpy(Fixture("f64_5.npy"));
  EXPECT_EQ(a.shape, (Shape{5}));
  ASSERT_EQ(a.data.size(), 5u);
  EXPECT_EQ(a.data[0], 0.5);
  EXPECT_EQ(a.data[1], -1.5);
  EXPECT_EQ(a.data[2], std::numeric_limits<double>::infinity());
  EXPECT_EQ(a.data[3], -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(a.data[4]));
}

TEST_F(NpyTest, ReadsZeroDimensionalAndEmpty) {
  const NpyArray scalar = ReadNpy(Fixture("f64_scalar.npy"));
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.data, (std::vector<double>{2.5}));

  const NpyArray empty = ReadNpy(Fixture("f32_0x3.npy"));
  EXPECT_EQ(empty.shape, (Shape{0, 3}));
  EXPECT_TRUE(empty.data.empty());
}

TEST_F(NpyTest, RejectsFortranOrder) {
  ExpectReadError(Fixture("fortran_f32_2x3.npy"),
                  {"fortran_order True is not supported: arrays must be in C order"});
}

TEST_F(NpyTest, RejectsOtherDtypes) {
  ExpectReadError(Fixture("int32_5.npy"),
                  {"dtype '<i4' is not supported: expected little-endian float32 '<f4' or "
                   "float64 '<f8'"});
  ExpectReadError(Fixture("big_endian_f4_5.npy"), {"dtype '>f4' is not supported", "big-endian"});
}

// --- Damaged files --------------------------------------------------------------

TEST_F(NpyTest, RejectsMissingFileAndDirectory) {
  ExpectReadError(Temp("does_not_exist.npy"), {"cannot open file"});
  ExpectReadError(dir_.string(), {"cannot open file", "not a regular file"});
}

TEST_F(NpyTest, RejectsBadMagic) {
  Bytes bytes = ReadBytes(Fixture("f32_4x40x3.npy"));
  bytes[1] = 'X';
  ExpectReadError(TempFile("bad_magic.npy", bytes), {"not a .npy file (bad magic)"});
  ExpectReadError(
      TempFile("text.npy", Bytes{'h', 'e', 'l', 'l', 'o', '\n', 'w', 'o', 'r', 'l', 'd'}),
      {"not a .npy file (bad magic)"});
  ExpectReadError(TempFile("empty.npy", {}), {"not a .npy file", "empty"});
}

TEST_F(NpyTest, RejectsUnknownFormatVersion) {
  Bytes bytes = ReadBytes(Fixture("f32_4x40x3.npy"));
  bytes[6] = 4;
  ExpectReadError(TempFile("v4.npy", bytes), {"unsupported .npy format version 4.0"});
  bytes[6] = 1;
  bytes[7] = 1;
  ExpectReadError(TempFile("v1_1.npy", bytes), {"unsupported .npy format version 1.1"});
}

TEST_F(NpyTest, RejectsTruncatedFiles) {
  const Bytes full = ReadBytes(Fixture("f32_4x40x3.npy"));
  ASSERT_EQ(full.size(), 128u + 1920u);
  // Cut inside the magic, the version, the length field and the header dict.
  for (const std::size_t cut : {3, 7, 9, 40, 127}) {
    SCOPED_TRACE(cut);
    const std::string path =
        TempFile("cut_" + std::to_string(cut) + ".npy", Bytes(full.begin(), full.begin() + cut));
    ExpectReadError(path, {"truncated header"});
  }
  // Cut inside the data.
  const std::string path = TempFile("cut_data.npy", Bytes(full.begin(), full.begin() + 128 + 1000));
  ExpectReadError(path, {"file holds 1000 bytes of data but shape (4, 40, 3) needs 1920"});
  const std::string header_only =
      TempFile("header_only.npy", Bytes(full.begin(), full.begin() + 128));
  ExpectReadError(header_only, {"file holds 0 bytes of data but shape (4, 40, 3) needs 1920"});
}

TEST_F(NpyTest, RejectsTrailingBytes) {
  Bytes bytes = ReadBytes(Fixture("f32_4x40x3.npy"));
  bytes.insert(bytes.end(), {1, 2, 3});
  ExpectReadError(TempFile("trailing.npy", bytes),
                  {"file holds 1923 bytes of data but shape (4, 40, 3) needs 1920", "extra bytes"});
}

TEST_F(NpyTest, RejectsHeaderLengthPastEndOfFile) {
  Bytes bytes = MakeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (), }\n", {}, 2);
  bytes[8] = bytes[9] = bytes[10] = bytes[11] = 0xff;  // header "length" 4 GiB
  ExpectReadError(TempFile("huge_len.npy", bytes), {"truncated header", "4294967295"});
}

// --- Header dict parsing ------------------------------------------------------------

TEST_F(NpyTest, ParsesHeaderVariants) {
  struct Case {
    std::string dict;
    Shape shape;
  };
  const std::vector<Case> cases = {
      // Other key order, double quotes, no spaces, no trailing comma or newline.
      {R"({"shape":(2,3),"fortran_order":False,"descr":"<f4"})", {2, 3}},
      // Spaces, tabs and newlines everywhere.
      {"  {\t'descr' :\n '<f4' , 'fortran_order' : False ,'shape' : ( 6 , ) , }  \n", {6}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 3, 1), }\n", {1, 2, 3, 1}},
      // Python 2-era NumPy wrote longs.
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (3L, 2L), }\n", {3, 2}},
      // Parenthesized dims and a parenthesized whole tuple are still a tuple.
      {"{'descr': '<f4', 'fortran_order': False, 'shape': ((6),), }", {6}},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': ((3, 2)), }", {3, 2}},
  };
  const std::vector<double> expected = {1, 2, 3, 4, 5, 6};
  const Bytes payload = FloatPayload({1, 2, 3, 4, 5, 6});
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].dict);
    const NpyArray a =
        ReadNpy(TempFile("variant" + std::to_string(i) + ".npy", MakeNpy(cases[i].dict, payload)));
    EXPECT_EQ(a.dtype, "<f4");
    EXPECT_EQ(a.shape, cases[i].shape);
    EXPECT_EQ(a.data, expected);
  }
  const NpyArray scalar =
      ReadNpy(TempFile("scalar.npy", MakeNpy("{'descr':'<f4','fortran_order':False,'shape':( )}",
                                             FloatPayload({7}))));
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.data, (std::vector<double>{7}));
}

TEST_F(NpyTest, RejectsUnparsableHeaders) {
  const std::vector<std::string> bad = {
      "",
      "not a dict",
      "{'descr': '<f4', 'fortran_order': False, 'shape': (6,), ",   // no '}'
      "{'descr': '<f4' 'fortran_order': False, 'shape': (6,)}",     // missing ','
      "{'descr' '<f4', 'fortran_order': False, 'shape': (6,)}",     // missing ':'
      "{'descr': '<f4, 'fortran_order': False, 'shape': (6,)}",     // unterminated string
      "{'descr': '<f4', 'fortran_order': false, 'shape': (6,)}",    // not a Python name
      "{'descr': '<f4', 'fortran_order': False, 'shape': (6,)} x",  // text after '}'
      "{'descr': '<f4', 'fortran_order': False, 'shape': (6.0,)}",  // a float
      "{'descr': '<f4', 'fortran_order': False, 'shape': (6,,)}",
      "{'descr': '<f4', 'fortran_order': False, 'shape': (6,}",
      "{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999999,)}",
      "{'descr': '<f4', 'fortran_order': False, 'shape': " + std::string(100, '[') +
          std::string(100, ']') + "}",
      "{1: '<f4', 'fortran_order': False, 'shape': (6,)}",  // key not a string
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    SCOPED_TRACE(bad[i]);
    const std::string path = TempFile("bad" + std::to_string(i) + ".npy",
                                      MakeNpy(bad[i], FloatPayload({1, 2, 3, 4, 5, 6})));
    ExpectReadError(path, {"cannot parse header dict"});
  }
}

TEST_F(NpyTest, RejectsWrongHeaderContents) {
  struct Case {
    std::string dict;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {"{'descr': '<f4', 'fortran_order': False}", "header has no 'shape' key"},
      // A parenthesized string is still a string key.
      {"{('descr'): '<f4'}", "header has no 'fortran_order' key"},
      {"{'descr': '<f4', 'shape': (6,)}", "header has no 'fortran_order' key"},
      {"{'fortran_order': False, 'shape': (6,)}", "header has no 'descr' key"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (6,), 'extra': 1}",
       "header has unexpected key 'extra'"},
      {"{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (6,)}",
       "header has key 'descr' twice"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (6)}",
       "shape (6) is not a tuple of non-negative integers"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': [6]}",
       "shape [6] is not a tuple of non-negative integers"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (-6,)}",
       "shape (-6,) is not a tuple of non-negative integers"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': ('6',)}",
       "shape ('6',) is not a tuple of non-negative integers"},
      {"{'descr': '<f4', 'fortran_order': 0, 'shape': (6,)}",
       "fortran_order must be True or False, not 0"},
      {"{'descr': '<f2', 'fortran_order': False, 'shape': (6,)}",
       "dtype '<f2' is not supported: expected little-endian float32 '<f4' or float64 '<f8'"},
      {"{'descr': '>f8', 'fortran_order': False, 'shape': (3,)}",
       "dtype '>f8' is not supported (big-endian)"},
      {"{'descr': [('x', '<f4')], 'fortran_order': False, 'shape': (6,)}",
       "dtype [('x', '<f4')] is not supported"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296, 4)}",
       "shape (4294967296, 4294967296, 4) is too large"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3)}",
       "file holds 24 bytes of data but shape (2, 3) needs 48"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].dict);
    const std::string path = TempFile("bad" + std::to_string(i) + ".npy",
                                      MakeNpy(cases[i].dict, FloatPayload({1, 2, 3, 4, 5, 6})));
    ExpectReadError(path, {cases[i].fragment});
  }
}

// --- Writing ------------------------------------------------------------------------

TEST_F(NpyTest, RoundTripsFloat64) {
  const Shape shape = {2, 3, 2};
  std::vector<double> data;
  for (int i = 0; i < 12; ++i) data.push_back(std::sqrt(i + 0.1) * (i % 2 ? -1e10 : 1e-10));
  data[5] = std::numeric_limits<double>::infinity();
  const std::string path = Temp("rt64.npy");
  WriteNpy(path, shape, data, /*as_float32=*/false);
  const NpyArray a = ReadNpy(path);
  EXPECT_EQ(a.dtype, "<f8");
  EXPECT_EQ(a.shape, shape);
  EXPECT_EQ(a.data, data);
}

TEST_F(NpyTest, RoundTripsFloat32) {
  const Shape shape = {3, 4};
  std::vector<double> data;
  for (int i = 0; i < 12; ++i) data.push_back(i / 7.0 - 0.5);
  const std::string path = Temp("rt32.npy");
  WriteNpy(path, shape, data, /*as_float32=*/true);
  const NpyArray a = ReadNpy(path);
  EXPECT_EQ(a.dtype, "<f4");
  EXPECT_EQ(a.shape, shape);
  ASSERT_EQ(a.data.size(), data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    EXPECT_EQ(a.data[i], static_cast<double>(static_cast<float>(data[i]))) << i;
  }

  const std::vector<float> floats = {1.25f, -3.5f, 1e-30f, 3e38f, 0.0f, -0.0f};
  WriteNpy(path, {6}, floats);
  const NpyArray b = ReadNpy(path);
  EXPECT_EQ(b.dtype, "<f4");
  EXPECT_EQ(b.shape, (Shape{6}));
  EXPECT_EQ(b.data, std::vector<double>(floats.begin(), floats.end()));
  EXPECT_TRUE(std::signbit(b.data[5]));
}

// The writer reproduces np.save byte for byte, header padding included.
TEST_F(NpyTest, WritesWhatNumPyWrites) {
  std::vector<float> f32;
  for (int i = 0; i < 480; ++i) f32.push_back(static_cast<float>((i - 240) * 0.125));
  WriteNpy(Temp("f32.npy"), {4, 40, 3}, f32);
  EXPECT_EQ(ReadBytes(Temp("f32.npy")), ReadBytes(Fixture("f32_4x40x3.npy")));

  std::vector<double> f64;
  for (int i = 0; i < 48; ++i) f64.push_back(i / 3.0 - 5.0);
  WriteNpy(Temp("f64.npy"), {2, 8, 3}, f64, /*as_float32=*/false);
  EXPECT_EQ(ReadBytes(Temp("f64.npy")), ReadBytes(Fixture("f64_2x8x3.npy")));

  const double inf = std::numeric_limits<double>::infinity();
  WriteNpy(Temp("f64_5.npy"), {5}, {0.5, -1.5, inf, -inf, std::numeric_limits<double>::quiet_NaN()},
           false);
  EXPECT_EQ(ReadBytes(Temp("f64_5.npy")), ReadBytes(Fixture("f64_5.npy")));

  WriteNpy(Temp("scalar.npy"), {}, std::vector<double>{2.5}, false);
  EXPECT_EQ(ReadBytes(Temp("scalar.npy")), ReadBytes(Fixture("f64_scalar.npy")));

  WriteNpy(Temp("empty.npy"), {0, 3}, std::vector<float>{});
  EXPECT_EQ(ReadBytes(Temp("empty.npy")), ReadBytes(Fixture("f32_0x3.npy")));
}

TEST_F(NpyTest, WrittenHeaderIsAlignedTo64Bytes) {
  const Shape shape = {8192, 40, 3};
  WriteNpy(Temp("vocab.npy"), shape, std::vector<float>(8192 * 40 * 3, 1.0f));
  const Bytes bytes = ReadBytes(Temp("vocab.npy"));
  const std::size_t header_end = bytes.size() - 8192 * 40 * 3 * 4;
  EXPECT_EQ(header_end % 64, 0u);
  EXPECT_EQ(bytes[6], 1);  // format 1.0
  EXPECT_EQ(bytes[header_end - 1], '\n');
  EXPECT_EQ(bytes[8] | (bytes[9] << 8), static_cast<int>(header_end - 10));
}

TEST_F(NpyTest, WriteRejectsBadInput) {
  const std::string path = Temp("bad.npy");
  ExpectInputError(
      [&] {
        WriteNpy(path, {2, 3}, std::vector<double>(5), false);
      },
      path, {"shape (2, 3) needs 6 values but data has 5"});
  ExpectInputError([&] { WriteNpy(path, {}, std::vector<float>{}); }, path,
                   {"shape () needs 1 values but data has 0"});
  EXPECT_FALSE(fs::exists(path));
  const std::string unwritable = Temp("no_such_dir/out.npy");
  ExpectInputError([&] { WriteNpy(unwritable, {1}, std::vector<float>{1}); }, unwritable,
                   {"cannot create the file: No such file or directory"});
}

// A vocabulary-sized file (8192 x 40 x 3 float32) round-trips exactly.
TEST_F(NpyTest, ReadsVocabularySizedFile) {
  const Shape shape = {8192, 40, 3};
  std::vector<float> data(8192 * 40 * 3);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<float>(i % 977) * 0.5f;
  const std::string path = Temp("vocab.npy");
  WriteNpy(path, shape, data);
  const NpyArray a = ReadNpy(path);
  ASSERT_EQ(a.shape, shape);
  ASSERT_EQ(a.data.size(), data.size());
  for (std::size_t i = 0; i < data.size(); ++i) ASSERT_EQ(a.data[i], static_cast<double>(data[i]));
}

}  // namespace
}  // namespace gtrs::core
