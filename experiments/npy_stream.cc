// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/npy_stream.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "physics/errors.h"

namespace phd::exp {
namespace {

static_assert(std::endian::native == std::endian::little, "the fields are written as '<f8', the machine's doubles");

constexpr std::size_t kBufferDoubles = 128 * 1024;  // 1 MiB
constexpr std::size_t kCountDigits = 20;            // room for any std::uint64_t row count

// A name as a Python string literal: single quotes, with ' and \ escaped (numpy reads the header with
// ast.literal_eval). Bytes >= 0x80 stay as they are: their header is then format 3.0 (UTF-8).
std::string python_literal(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "'";
}

std::string dict_before_count(const std::vector<std::string>& names) {
  std::string d = "{'descr': [";
  for (std::size_t c = 0; c < names.size(); ++c) d += (c ? ", (" : "(") + python_literal(names[c]) + ", '<f8')";
  return d + "], 'fortran_order': False, 'shape': (";
}

constexpr const char* kDictAfterCount = ",), }";

}  // namespace

std::string NpyStream::header(const std::vector<std::string>& names, std::uint64_t rows) {
  const std::string before = dict_before_count(names);
  const bool utf8 = std::any_of(before.begin(), before.end(), [](char ch) { return static_cast<unsigned char>(ch) >= 0x80; });
  const std::size_t longest = before.size() + kCountDigits + std::strlen(kDictAfterCount) + 1;  // + '\n'
  // Format 1.0 has a 2-byte header length, 2.0 and 3.0 (UTF-8) a 4-byte one; the whole header is
  // padded to a multiple of 64 bytes, as numpy writes it.
  const int major = utf8 ? 3 : ((10 + longest + 63) / 64 * 64 - 10 > 0xffff ? 2 : 1);
  const std::size_t preamble = major == 1 ? 10 : 12;
  const std::size_t total = (preamble + longest + 63) / 64 * 64;
  const std::size_t dict_len = total - preamble;
  std::string h = "\x93NUMPY";
  h += static_cast<char>(major);
  h += '\0';
  for (std::size_t b = 0; b < preamble - 8; ++b) h += static_cast<char>((dict_len >> (8 * b)) & 0xff);
  h += before + std::to_string(rows) + kDictAfterCount;
  h.resize(total - 1, ' ');
  h += '\n';
  return h;
}

NpyStream::NpyStream(const std::string& path, std::string target, const std::vector<std::string>& names)
    : target_(std::move(target)), names_(names), columns_(names.size()) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw InputError(target_ + ": cannot write file");
  buffer_.resize(std::max(kBufferDoubles, columns_));
  const std::string h = header(names_, 0);
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) fail();
}

NpyStream::~NpyStream() {
  if (file_ != nullptr) std::fclose(file_);
}

void NpyStream::row(const double* values) {
  if (columns_ == 0) return;
  if (buffer_.size() - used_ < columns_) flush();
  std::memcpy(buffer_.data() + used_, values, columns_ * sizeof(double));
  used_ += columns_;
  ++rows_;
}

void NpyStream::flush() {
  if (file_ == nullptr) return;
  if (used_ > 0 && std::fwrite(buffer_.data(), sizeof(double), used_, file_) != used_) fail();
  used_ = 0;
}

void NpyStream::close() {
  if (file_ == nullptr) return;
  flush();
  const std::string h = header(names_, rows_);
  if (std::fseek(file_, 0, SEEK_SET) != 0 || std::fwrite(h.data(), 1, h.size(), file_) != h.size()) fail();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) throw InputError(target_ + ": cannot write file (disk full?)");
}

void NpyStream::fail() {
  std::fclose(file_);
  file_ = nullptr;
  throw InputError(target_ + ": cannot write file (disk full?)");
}

}  // namespace phd::exp
