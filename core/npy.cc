#include "core/npy.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "core/error.h"
#include "core/files.h"

namespace gtrs::core {
namespace {

// The payload is copied byte for byte into native floats, which is only right
// on a little-endian machine with IEEE-754 float and double.
static_assert(std::endian::native == std::endian::little, "npy.cc assumes a little-endian host");
static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4);
static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8);

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLen = 6;              // "\x93NUMPY"
constexpr std::size_t kMagicAndVersionLen = 8;    // NumPy's MAGIC_LEN: magic + major + minor
constexpr std::size_t kArrayAlign = 64;           // NumPy's ARRAY_ALIGN
constexpr std::size_t kGrowthAxisMaxDigits = 21;  // NumPy's GROWTH_AXIS_MAX_DIGITS
constexpr int kMaxNesting = 32;                   // bounds recursion on hostile headers
constexpr char kExpectedDtypes[] = "expected little-endian float32 '<f4' or float64 '<f8'";

// A file's bytes mapped read-only and populated in one call: a vocabulary
// is megabytes, and copying it into a fresh buffer cost one page fault per
// 4 KiB, which on a virtual machine took longer than the conversion.
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
    struct stat st;
    if (::fstat(fd_, &st) != 0) {
      const int err = errno;
      Close();
      throw InputError(path, std::string("cannot open file: ") + std::strerror(err));
    }
    // open succeeds on a directory; reject anything but a regular file.
    if (!S_ISREG(st.st_mode)) {
      Close();
      throw InputError(path, "cannot open file: not a regular file");
    }
    length_ = static_cast<std::size_t>(st.st_size);
    if (length_ == 0) return;
    void* p = ::mmap(nullptr, length_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd_, 0);
    if (p == MAP_FAILED) {
      const int err = errno;
      Close();
      throw InputError(path, std::string("cannot read file: ") + std::strerror(err));
    }
    data_ = static_cast<const unsigned char*>(p);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile() { Close(); }

  const unsigned char* data() const { return data_; }
  std::size_t size() const { return length_; }
  bool empty() const { return length_ == 0; }
  unsigned char operator[](std::size_t i) const { return data_[i]; }

 private:
  void Close() {
    if (data_ != nullptr) ::munmap(const_cast<unsigned char*>(data_), length_);
    if (fd_ >= 0) ::close(fd_);
    data_ = nullptr;
    fd_ = -1;
  }
  int fd_ = -1;
  const unsigned char* data_ = nullptr;
  std::size_t length_ = 0;
};

// A Python literal as it can appear in a .npy header.
struct PyValue {
  enum class Kind { kString, kBool, kNone, kInt, kTuple, kList };
  Kind kind = Kind::kNone;
  std::string text;            // kString: the decoded string
  bool flag = false;           // kBool
  std::int64_t integer = 0;    // kInt
  std::vector<PyValue> items;  // kTuple, kList
  std::string_view source;     // the literal as written, for messages
};

// Shows (a prefix of) the header in a message, with control bytes escaped.
std::string QuoteHeader(std::string_view header) {
  while (!header.empty() && (header.back() == ' ' || header.back() == '\n')) {
    header.remove_suffix(1);
  }
  constexpr std::size_t kMaxShown = 160;
  std::string out = "\"";
  for (std::size_t i = 0; i < header.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(header[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (header.size() > kMaxShown) out += "...";
  return out + "\"";
}

// Recursive-descent parser for the header dict, e.g.
// {'descr': '<f4', 'fortran_order': False, 'shape': (8192, 40, 3), }
// It accepts the Python literal grammar NumPy's writers produce (any
// whitespace, key order, quote style, trailing commas, Python 2 'L' suffixes)
// and nothing that would need evaluating.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& path) : text_(text), path_(path) {}

  std::vector<std::pair<std::string, PyValue>> ParseDict() {
    std::vector<std::pair<std::string, PyValue>> entries;
    SkipSpace();
    Expect('{', "at the start of the header");
    SkipSpace();
    while (!TryConsume('}')) {
      PyValue key = ParseValue(1);
      if (key.kind != PyValue::Kind::kString) {
        Fail("dict key " + std::string(key.source) + " is not a string", key.source);
      }
      SkipSpace();
      Expect(':', "after a dict key");
      PyValue value = ParseValue(1);
      entries.emplace_back(std::move(key.text), std::move(value));
      SkipSpace();
      if (TryConsume(',')) {
        SkipSpace();
      } else if (AtEnd()) {
        Fail("header ends before the closing '}'");
      } else if (Peek() != '}') {
        Fail("expected ',' or '}' after a dict value");
      }
    }
    SkipSpace();
    if (pos_ != text_.size()) Fail("unexpected text after the closing '}'");
    return entries;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { Fail(what, pos_); }
  [[noreturn]] void Fail(const std::string& what, std::string_view at) const {
    Fail(what, static_cast<std::size_t>(at.data() - text_.data()));
  }
  [[noreturn]] void Fail(const std::string& what, std::size_t offset) const {
    throw InputError(path_, "cannot parse header dict: " + what + " (at header byte " +
                                std::to_string(offset) + " of " + QuoteHeader(text_) + ")");
  }

  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek() const { return AtEnd() ? '\0' : text_[pos_]; }

  void SkipSpace() {
    while (!AtEnd()) {
      const char c = text_[pos_];
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') break;
      ++pos_;
    }
  }

  bool TryConsume(char c) {
    if (AtEnd() || text_[pos_] != c) return false;
    ++pos_;
    return true;
  }

  void Expect(char c, const char* context) {
    if (TryConsume(c)) return;
    if (AtEnd()) Fail(std::string("header ends where '") + c + "' was expected " + context);
    Fail(std::string("expected '") + c + "' " + context);
  }

  static bool IsNameChar(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  }

  PyValue ParseValue(int depth) {
    if (depth > kMaxNesting) Fail("literals nested too deeply");
    SkipSpace();
    const std::size_t start = pos_;
    PyValue value;
    const char c = Peek();
    if (AtEnd()) {
      Fail("header ends where a value was expected");
    } else if (c == '\'' || c == '"') {
      value.kind = PyValue::Kind::kString;
      value.text = ParseString();
    } else if (c == '(' || c == '[') {
      value = ParseSequence(depth);
    } else if (c == '-' || c == '+' || (c >= '0' && c <= '9')) {
      value.kind = PyValue::Kind::kInt;
      value.integer = ParseInt();
    } else if (IsNameChar(c)) {
      while (!AtEnd() && IsNameChar(text_[pos_])) ++pos_;
      const std::string_view name = text_.substr(start, pos_ - start);
      if (name == "True" || name == "False") {
        value.kind = PyValue::Kind::kBool;
        value.flag = name == "True";
      } else if (name == "None") {
        value.kind = PyValue::Kind::kNone;
      } else {
        Fail("unexpected name '" + std::string(name) + "'", start);
      }
    } else {
      Fail(std::string("unexpected character '") + c + "'");
    }
    // ParseSequence already set a source that includes the parens of "(x)".
    if (value.source.empty()) value.source = text_.substr(start, pos_ - start);
    return value;
  }

  // Python's "(x)" is x itself, "(x,)" and "()" are tuples, "[...]" a list.
  PyValue ParseSequence(int depth) {
    const std::size_t start = pos_;
    const char open = text_[pos_++];
    const char close = open == '(' ? ')' : ']';
    PyValue seq;
    seq.kind = open == '(' ? PyValue::Kind::kTuple : PyValue::Kind::kList;
    bool saw_comma = false;
    SkipSpace();
    while (!TryConsume(close)) {
      seq.items.push_back(ParseValue(depth + 1));
      SkipSpace();
      if (TryConsume(',')) {
        saw_comma = true;
        SkipSpace();
      } else if (Peek() != close) {
        if (AtEnd()) Fail(std::string("header ends inside '") + open + "...'", start);
        Fail(std::string("expected ',' or '") + close + "'");
      }
    }
    seq.source = text_.substr(start, pos_ - start);
    if (seq.kind == PyValue::Kind::kTuple && seq.items.size() == 1 && !saw_comma) {
      PyValue inner = std::move(seq.items.front());
      inner.source = seq.source;
      return inner;
    }
    return seq;
  }

  std::string ParseString() {
    const std::size_t start = pos_;
    const char quote = text_[pos_++];
    std::string out;
    while (true) {
      if (AtEnd() || text_[pos_] == '\n') Fail("unterminated string", start);
      const char c = text_[pos_++];
      if (c == quote) return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (AtEnd()) Fail("unterminated string", start);
      const char e = text_[pos_++];
      switch (e) {
        case '\\':
        case '\'':
        case '"':
          out += e;
          break;
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        case 'r':
          out += '\r';
          break;
        default:  // Python keeps unknown escapes verbatim.
          out += '\\';
          out += e;
      }
    }
  }

  std::int64_t ParseInt() {
    const std::size_t start = pos_;
    bool negative = false;
    if (Peek() == '-' || Peek() == '+') negative = text_[pos_++] == '-';
    SkipSpace();  // Python allows "- 1"
    if (AtEnd() || text_[pos_] < '0' || text_[pos_] > '9') Fail("malformed number", start);
    std::uint64_t magnitude = 0;
    while (!AtEnd() && text_[pos_] >= '0' && text_[pos_] <= '9') {
      const unsigned digit = static_cast<unsigned>(text_[pos_] - '0');
      if (magnitude > (std::numeric_limits<std::uint64_t>::max() - digit) / 10) {
        Fail("integer is too large", start);
      }
      magnitude = magnitude * 10 + digit;
      ++pos_;
    }
    if (Peek() == 'L' || Peek() == 'l') ++pos_;  // Python 2 long, written by old NumPy
    if (!AtEnd() && (IsNameChar(text_[pos_]) || text_[pos_] == '.')) {
      Fail("malformed number (only integers are expected in a header)", start);
    }
    const auto max = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    if (magnitude > max) Fail("integer is too large", start);
    const auto value = static_cast<std::int64_t>(magnitude);
    return negative ? -value : value;
  }

  std::string_view text_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

struct Header {
  std::string descr;
  std::size_t item_size = 0;
  std::vector<std::size_t> shape;
};

// Checks the parsed dict has exactly NumPy's three keys with values we accept.
Header InterpretHeader(const std::vector<std::pair<std::string, PyValue>>& entries,
                       const std::string& path) {
  const PyValue* descr = nullptr;
  const PyValue* fortran_order = nullptr;
  const PyValue* shape = nullptr;
  for (const auto& [key, value] : entries) {
    const PyValue** slot = key == "descr"           ? &descr
                           : key == "fortran_order" ? &fortran_order
                           : key == "shape"         ? &shape
                                                    : nullptr;
    if (slot == nullptr) {
      throw InputError(path, "header has unexpected key '" + key +
                                 "' (expected only 'descr', 'fortran_order' and 'shape')");
    }
    if (*slot != nullptr) throw InputError(path, "header has key '" + key + "' twice");
    *slot = &value;
  }
  const std::pair<const char*, const PyValue*> required[] = {
      {"descr", descr}, {"fortran_order", fortran_order}, {"shape", shape}};
  for (const auto& [name, value] : required) {
    if (value == nullptr) throw InputError(path, std::string("header has no '") + name + "' key");
  }

  Header header;
  if (descr->kind != PyValue::Kind::kString) {
    throw InputError(path, "dtype " + std::string(descr->source) +
                               " is not supported (not a simple dtype): " + kExpectedDtypes);
  }
  header.descr = descr->text;
  if (header.descr == "<f4") {
    header.item_size = 4;
  } else if (header.descr == "<f8") {
    header.item_size = 8;
  } else {
    const bool big_endian = !header.descr.empty() && header.descr[0] == '>';
    throw InputError(path, "dtype '" + header.descr + "' is not supported" +
                               (big_endian ? " (big-endian)" : "") + ": " + kExpectedDtypes);
  }

  if (fortran_order->kind != PyValue::Kind::kBool) {
    throw InputError(
        path, "fortran_order must be True or False, not " + std::string(fortran_order->source));
  }
  if (fortran_order->flag) {
    throw InputError(path, "fortran_order True is not supported: arrays must be in C order");
  }

  const auto bad_shape = [&] {
    return InputError(
        path, "shape " + std::string(shape->source) + " is not a tuple of non-negative integers");
  };
  if (shape->kind != PyValue::Kind::kTuple) throw bad_shape();
  for (const PyValue& dim : shape->items) {
    if (dim.kind != PyValue::Kind::kInt || dim.integer < 0) throw bad_shape();
    header.shape.push_back(static_cast<std::size_t>(dim.integer));
  }
  return header;
}

// prod(shape) * item_size, or false if that overflows size_t.
bool PayloadBytes(const std::vector<std::size_t>& shape, std::size_t item_size,
                  std::size_t* bytes) {
  std::size_t total = item_size;
  for (const std::size_t dim : shape) {
    if (dim != 0 && total > std::numeric_limits<std::size_t>::max() / dim) return false;
    total *= dim;
  }
  *bytes = total;
  return true;
}

std::uint32_t ReadLittleEndian(const unsigned char* p, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

// The dict text np.save writes: sorted keys, repr() values, a trailing ", ",
// then spaces so the header can grow in place when axis 0 grows.
std::string HeaderDict(const std::vector<std::size_t>& shape, const char* descr) {
  std::string dict = std::string("{'descr': '") + descr +
                     "', 'fortran_order': False, 'shape': " + FormatShape(shape) + ", }";
  if (!shape.empty()) {
    const std::size_t digits = std::to_string(shape.front()).size();
    if (digits < kGrowthAxisMaxDigits) dict.append(kGrowthAxisMaxDigits - digits, ' ');
  }
  return dict;
}

// Preamble + padded header, as NumPy's _wrap_header: 1.0 unless the header
// needs more than 1.0's 16-bit length field.
std::string WrapHeader(const std::string& dict) {
  const std::size_t hlen = dict.size() + 1;  // + the final '\n'
  for (const std::size_t len_bytes : {std::size_t{2}, std::size_t{4}}) {
    const std::size_t pad = kArrayAlign - (kMagicAndVersionLen + len_bytes + hlen) % kArrayAlign;
    const std::size_t total = hlen + pad;
    const std::size_t limit = len_bytes == 2 ? 0xffff : 0xffffffff;
    if (total > limit) continue;
    std::string out(kMagic, kMagicLen);
    out += static_cast<char>(len_bytes == 2 ? 1 : 2);  // major version
    out += '\0';                                       // minor version
    for (std::size_t i = 0; i < len_bytes; ++i) out += static_cast<char>((total >> (8 * i)) & 0xff);
    out += dict;
    out.append(pad, ' ');
    out += '\n';
    return out;
  }
  throw std::length_error("npy header too long");  // unreachable for any real shape
}

void WriteNpyBytes(const std::string& path, const std::vector<std::size_t>& shape,
                   const char* descr, const void* payload, std::size_t count,
                   std::size_t item_size) {
  std::size_t bytes = 0;
  if (!PayloadBytes(shape, item_size, &bytes)) {
    throw InputError(path, "shape " + FormatShape(shape) + " is too large");
  }
  if (bytes / item_size != count) {
    throw InputError(path, "shape " + FormatShape(shape) + " needs " +
                               std::to_string(bytes / item_size) + " values but data has " +
                               std::to_string(count));
  }
  // One buffer, written atomically: the file is either there whole or reported.
  std::string out = WrapHeader(HeaderDict(shape, descr));
  const std::size_t header_size = out.size();
  out.resize(header_size + bytes);
  if (bytes > 0) std::memcpy(out.data() + header_size, payload, bytes);

  WriteFileAtomic(path, out);
}

}  // namespace

std::string FormatShape(const std::vector<std::size_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  if (shape.size() == 1) out += ',';
  return out + ")";
}

void VisitNpy(const std::string& path, const std::function<void(const NpyHeader&)>& on_header,
              const std::function<void(const double* values, std::size_t n)>& visit) {
  const MappedFile bytes(path);
  const std::size_t n = bytes.size();

  if (n == 0) throw InputError(path, "not a .npy file (file is empty)");
  if (std::memcmp(bytes.data(), kMagic, std::min(n, kMagicLen)) != 0) {
    throw InputError(path, "not a .npy file (bad magic)");
  }
  if (n < kMagicAndVersionLen) {
    throw InputError(path, "truncated header: file ends after " + std::to_string(n) +
                               " bytes, before the format version");
  }
  const unsigned major = bytes[6];
  const unsigned minor = bytes[7];
  if (major < 1 || major > 3 || minor != 0) {
    throw InputError(path, "unsupported .npy format version " + std::to_string(major) + "." +
                               std::to_string(minor) + " (expected 1.0, 2.0 or 3.0)");
  }
  const std::size_t len_bytes = major == 1 ? 2 : 4;
  const std::size_t header_start = kMagicAndVersionLen + len_bytes;
  if (n < header_start) {
    throw InputError(path, "truncated header: file ends after " + std::to_string(n) +
                               " bytes, inside the header length field");
  }
  const std::size_t header_len = ReadLittleEndian(bytes.data() + kMagicAndVersionLen, len_bytes);
  if (n - header_start < header_len) {
    throw InputError(path, "truncated header: header is " + std::to_string(header_len) +
                               " bytes long but the file holds only " +
                               std::to_string(n - header_start) + " of them");
  }

  // Formats 1.0/2.0 are latin-1 and 3.0 is UTF-8; the dict's syntax is ASCII
  // in both, so the bytes are parsed as they are.
  const std::string_view header_text(reinterpret_cast<const char*>(bytes.data()) + header_start,
                                     header_len);
  const Header header = InterpretHeader(HeaderParser(header_text, path).ParseDict(), path);

  std::size_t needed = 0;
  if (!PayloadBytes(header.shape, header.item_size, &needed)) {
    throw InputError(path, "shape " + FormatShape(header.shape) + " is too large");
  }
  const std::size_t data_start = header_start + header_len;
  const std::size_t held = n - data_start;
  if (held != needed) {
    throw InputError(
        path, "file holds " + std::to_string(held) + " bytes of data but shape " +
                  FormatShape(header.shape) + " needs " + std::to_string(needed) +
                  (held < needed ? " (data is truncated)" : " (extra bytes after the data)"));
  }

  on_header({header.shape, header.descr});
  const std::size_t count = needed / header.item_size;
  // Whole rows of the last axis per chunk, converted in a buffer that stays
  // in cache. memcpy per item: the payload need not be aligned (data_start
  // is only 16- or 64-aligned by convention); compilers make plain loads.
  constexpr std::size_t kChunkValues = 4096;
  const std::size_t row =
      header.shape.empty() || header.shape.back() == 0 ? 1 : header.shape.back();
  const std::size_t chunk = std::max<std::size_t>(1, kChunkValues / row) * row;
  std::vector<double> buffer(std::min(chunk, count));
  const unsigned char* src = bytes.data() + data_start;
  for (std::size_t first = 0; first < count; first += chunk) {
    const std::size_t n_values = std::min(chunk, count - first);
    if (header.item_size == 4) {
      for (std::size_t i = 0; i < n_values; ++i) {
        float v;
        std::memcpy(&v, src + 4 * (first + i), 4);
        buffer[i] = v;
      }
    } else {
      std::memcpy(buffer.data(), src + 8 * first, 8 * n_values);
    }
    visit(buffer.data(), n_values);
  }
}

NpyArray ReadNpy(const std::string& path) {
  NpyArray array;
  VisitNpy(
      path,
      [&](const NpyHeader& header) {
        array.shape = header.shape;
        array.dtype = header.dtype;
        std::size_t count = 1;
        for (std::size_t d : header.shape) count *= d;
        array.data.reserve(count);
      },
      [&](const double* values, std::size_t n) {
        array.data.insert(array.data.end(), values, values + n);
      });
  return array;
}

void WriteNpy(const std::string& path, const std::vector<std::size_t>& shape,
              const std::vector<double>& data, bool as_float32) {
  if (!as_float32) {
    WriteNpyBytes(path, shape, "<f8", data.data(), data.size(), sizeof(double));
    return;
  }
  const std::vector<float> narrowed(data.begin(), data.end());
  WriteNpyBytes(path, shape, "<f4", narrowed.data(), narrowed.size(), sizeof(float));
}

void WriteNpy(const std::string& path, const std::vector<std::size_t>& shape,
              const std::vector<float>& data) {
  WriteNpyBytes(path, shape, "<f4", data.data(), data.size(), sizeof(float));
}

}  // namespace gtrs::core
