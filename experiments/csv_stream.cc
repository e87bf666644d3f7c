// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/csv_stream.h"

// fmt's Dragonbox compiled into this file: header-only, with the full table of cached powers of ten
// (the library's build recomputes each from a table of 1/27th the size: ~1.5x the time per number
// here), in a namespace of its own so that it is never taken for the library's (same digits either
// way: both are exact).
#define FMT_HEADER_ONLY
#define FMT_USE_FULL_CACHE_DRAGONBOX 1
#define FMT_BEGIN_NAMESPACE \
  namespace fmt {           \
  inline namespace phd_csv_v9 {
#define FMT_END_NAMESPACE \
  }                       \
  }
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "experiments/output.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

constexpr std::size_t kBufferBytes = 1024 * 1024;
constexpr std::size_t kNumberBytes = kShortestDoubleChars;

// "00" "01" ... "99": two digits per division.
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

constexpr std::uint64_t kPow10[20] = {1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull,
    100000000ull, 1000000000ull, 10000000000ull, 100000000000ull, 1000000000000ull, 10000000000000ull,
    100000000000000ull, 1000000000000000ull, 10000000000000000ull, 100000000000000000ull,
    1000000000000000000ull, 10000000000000000000ull};

// The number of decimal digits of d > 0: log10(2) ~ 1233 / 4096 gives it or one less, the table tells.
[[gnu::always_inline]] inline int digit_count(std::uint64_t d) {
  const int guess = (std::bit_width(d) * 1233) >> 12;
  return guess + (d >= kPow10[guess] ? 1 : 0);
}

static_assert(std::endian::native == std::endian::little, "digit words are laid out little-endian");

// The eight digits of v < 10^8, zero padded, as the bytes of one word (first digit lowest): stored
// with one write, never read back from memory (a load across small stores stalls).
[[gnu::always_inline]] inline std::uint64_t ascii_8_digits(std::uint32_t v) {
  const std::uint32_t hi = v / 10000, lo = v % 10000;
  std::uint16_t a, b, c, d;
  std::memcpy(&a, kDigitPairs + 2 * (hi / 100), 2);
  std::memcpy(&b, kDigitPairs + 2 * (hi % 100), 2);
  std::memcpy(&c, kDigitPairs + 2 * (lo / 100), 2);
  std::memcpy(&d, kDigitPairs + 2 * (lo % 100), 2);
  return std::uint64_t{a} | std::uint64_t{b} << 16 | std::uint64_t{c} << 32 | std::uint64_t{d} << 48;
}

// The low n digits of v (1 <= n <= 20, zero padded) at dst; may write up to 8 bytes beyond them.
[[gnu::always_inline]] inline void write_digits(char* dst, std::uint64_t v, int n) {
  if (n <= 8) {
    const std::uint64_t w = ascii_8_digits(static_cast<std::uint32_t>(v)) >> (8 * (8 - n));
    std::memcpy(dst, &w, 8);
    return;
  }
  const std::uint64_t low = v % 100000000, high = v / 100000000;
  const std::uint64_t w = ascii_8_digits(static_cast<std::uint32_t>(low));
  if (n <= 16) {
    const std::uint64_t h = ascii_8_digits(static_cast<std::uint32_t>(high)) >> (8 * (16 - n));
    std::memcpy(dst, &h, 8);
  } else {  // doubles have at most 17 significant digits
    const std::uint64_t t = ascii_8_digits(static_cast<std::uint32_t>(high / 100000000)) >> (8 * (24 - n));
    const std::uint64_t m = ascii_8_digits(static_cast<std::uint32_t>(high % 100000000));
    std::memcpy(dst, &t, 8);
    std::memcpy(dst + n - 16, &m, 8);
  }
  std::memcpy(dst + n - 8, &w, 8);
}

}  // namespace

char* write_shortest(char* p, double value) {
  if (value == 0.0) {  // "0" or "-0" (a set point, an unused input: often a whole column)
    *p = '-';
    p += std::signbit(value) ? 1 : 0;
    *p = '0';
    return p + 1;
  }
  if (!std::isfinite(value)) return std::to_chars(p, p + kNumberBytes, value).ptr;
  // value = +-significand * 10^exponent, the significand the shortest that reads back as value (ties
  // to the nearest, then to even: the digits std::to_chars's Ryu finds too).
  const auto dec = fmt::detail::dragonbox::to_decimal(std::abs(value));
  const int e = dec.exponent;
  // Integers: std::to_chars prints a long one exactly rather than its shortest digits and zeros.
  if (e >= 0) return std::to_chars(p, p + kNumberBytes, value).ptr;
  // The word-sized writes below may pass the end by up to 8 bytes; kShortestDoubleChars covers it.
  const std::uint64_t sig = dec.significand;
  const int n = digit_count(sig);  // at most 17
  const int sci = e + n - 1;       // the exponent of the scientific form
  *p = '-';
  p += value < 0.0 ? 1 : 0;
  if (sci >= 0) {  // fixed, the point inside the digits (e < 0): shorter than any scientific form
    const int fraction = n - sci - 1;
    // The whole part, sig / 10^fraction, without a division: the integer part of |value| (< 10^17,
    // exact). The same, since value is not a whole number (that would have e >= 0) and no whole
    // number lies between value and its shortest digits (it would be in the rounding interval too,
    // with fewer digits).
    const std::uint64_t whole = static_cast<std::uint64_t>(std::abs(value));
    write_digits(p, whole, sci + 1);
    p[sci + 1] = '.';
    write_digits(p + sci + 2, sig - whole * kPow10[fraction], fraction);
    return p + n + 1;
  }
  const int sci_chars = n + (n > 1 ? 1 : 0) + 2 + (sci <= -100 ? 3 : 2);  // d[.ddd]e-XX
  const int fixed_chars = n + 1 - sci;                                   // 0.000ddd
  if (fixed_chars <= sci_chars) {  // then at most 4 zeros after the point
    std::memcpy(p, "0.0000", 6);
    p += 1 - sci;
    write_digits(p, sig, n);
    return p + n;
  }
  write_digits(p + 1, sig, n);  // d.ddd: the first digit moved before the point
  p[0] = p[1];
  p[1] = '.';
  p += n > 1 ? n + 1 : 1;
  std::memcpy(p, "e-", 2);
  const int x = -sci;
  if (x >= 100) {
    p[2] = static_cast<char>('0' + x / 100);
    std::memcpy(p + 3, kDigitPairs + 2 * (x % 100), 2);
    return p + 5;
  }
  std::memcpy(p + 2, kDigitPairs + 2 * x, 2);
  return p + 4;
}

CsvStream::CsvStream(const std::string& path, std::string target, const std::vector<std::string>& names)
    : target_(std::move(target)), columns_(names.size()) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw InputError(target_ + ": cannot write file");
  buffer_.resize(std::max(kBufferBytes, columns_ * (kNumberBytes + 1) + 1));
  magnitudes_.resize(columns_);
  starts_.resize(columns_ + 1);
  std::string head;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (c) head += ',';
    head += csv_field(names[c]);
  }
  head += '\n';
  if (std::fwrite(head.data(), 1, head.size(), file_) != head.size()) fail();
}

CsvStream::~CsvStream() {
  if (file_ != nullptr) std::fclose(file_);
}

// A row often repeats a magnitude (a measured signal equal to the true one, an error that is its
// negation): such a number copies the characters of the earlier one, the sign set, since
// std::to_chars(-x) is "-" followed by std::to_chars(x). Only the previous kLookBack numbers are searched.
void CsvStream::row(const double* values) {
  if (columns_ == 0) return;
  if (buffer_.size() - used_ < columns_ * (kNumberBytes + 1)) flush();
  char* const row_start = buffer_.data() + used_;
  char* p = row_start;
  constexpr std::uint64_t kMagnitude = ~(std::uint64_t{1} << 63);
  for (std::size_t c = 0; c < columns_; ++c) {
    const double v = values[c];
    const std::uint64_t magnitude = std::bit_cast<std::uint64_t>(v) & kMagnitude;
    std::size_t match = c;  // none
    for (std::size_t k = c, first = c > kLookBack ? c - kLookBack : 0; k-- > first;) {
      if (magnitudes_[k] == magnitude) {
        match = k;
        break;
      }
    }
    char* const start = p;
    if (match < c) {
      const char* from = row_start + starts_[match];
      const char* to = row_start + starts_[match + 1] - 1;  // before its comma
      if (*from == '-') ++from;
      *p = '-';
      p += std::signbit(v) ? 1 : 0;
      char text[24];  // the text (at most 23 characters without its sign) and what follows it
      std::memcpy(text, from, sizeof text);
      std::memcpy(p, text, sizeof text);
      p += to - from;
    } else {
      p = write_shortest(p, v);
    }
    magnitudes_[c] = magnitude;
    starts_[c] = static_cast<std::uint32_t>(start - row_start);
    *p++ = ',';
    starts_[c + 1] = static_cast<std::uint32_t>(p - row_start);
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

}  // namespace phd::exp
