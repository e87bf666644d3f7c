#include "experiments/csv_stream.h"

#include <algorithm>
#include <charconv>

#include "experiments/output.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

constexpr std::size_t kBufferBytes = 64 * 1024;
constexpr std::size_t kNumberBytes = 32;  // std::to_chars of any double fits in 24 characters

}  // namespace

CsvStream::CsvStream(const std::string& path, std::string target, const std::vector<std::string>& names)
    : target_(std::move(target)), columns_(names.size()) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw InputError(target_ + ": cannot write file");
  buffer_.resize(std::max(kBufferBytes, columns_ * (kNumberBytes + 1) + 1));
  std::string head;
  for (std::size_t c = 0; c < names.size(); ++c) head += (c ? "," : "") + names[c];
  head += '\n';
  if (std::fwrite(head.data(), 1, head.size(), file_) != head.size()) fail();
}

CsvStream::~CsvStream() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvStream::row(const double* values) {
  if (columns_ == 0) return;
  if (buffer_.size() - used_ < columns_ * (kNumberBytes + 1)) flush();
  char* p = buffer_.data() + used_;
  for (std::size_t c = 0; c < columns_; ++c) {
    p = std::to_chars(p, p + kNumberBytes, values[c]).ptr;
    *p++ = ',';
  }
  p[-1] = '\n';
  used_ = static_cast<std::size_t>(p - buffer_.data());
}

void CsvStream::flush() {
  if (file_ == nullptr) return;
  if (used_ > 0 && std::fwrite(buffer_.data(), 1, used_, file_) != used_) fail();
  used_ = 0;
}

void CsvStream::close() {
  if (file_ == nullptr) return;
  flush();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) throw InputError(target_ + ": cannot write file (disk full?)");
}

void CsvStream::fail() {
  std::fclose(file_);
  file_ = nullptr;
  throw InputError(target_ + ": cannot write file (disk full?)");
}

std::unique_ptr<CsvStream> open_csv_stream(const OutputDir& out, const std::string& relative,
                                           const std::vector<std::string>& names) {
  return std::make_unique<CsvStream>(out.path(relative), out.final_path() + "/" + relative, names);
}

}  // namespace phd::exp
