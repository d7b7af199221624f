#include "ite/qd/state_text.hpp"

#include <array>
#include <charconv>
#include <stdexcept>
#include <system_error>

namespace ite::qd::detail {

void StateWriter::separate() {
  if (!out_.empty()) {
    out_ += ' ';
  }
}

void StateWriter::tag(std::string_view word) {
  separate();
  out_ += word;
}

void StateWriter::u64(std::uint64_t value) {
  separate();
  out_ += std::to_string(value);
}

void StateWriter::real(double value) {
  separate();
  std::array<char, 64> buffer{};
  const std::to_chars_result r =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::hex);
  out_.append(buffer.data(), r.ptr);
}

void StateWriter::reals(const std::vector<double>& values) {
  u64(values.size());
  for (double v : values) {
    real(v);
  }
}

void StateWriter::text(std::string_view value) {
  u64(value.size());
  out_ += ' ';
  out_ += value;
}

StateReader::StateReader(std::string_view text, std::string where)
    : text_(text), where_(std::move(where)) {}

void StateReader::fail(const std::string& message) const {
  throw std::invalid_argument(where_ + ": malformed state at character " + std::to_string(pos_)
                              + ": " + message);
}

std::string_view StateReader::token(const char* what) {
  while (pos_ < text_.size() && text_[pos_] == ' ') {
    ++pos_;
  }
  const std::size_t begin = pos_;
  while (pos_ < text_.size() && text_[pos_] != ' ') {
    ++pos_;
  }
  if (begin == pos_) {
    fail(std::string("the text ends, expected ") + what);
  }
  return text_.substr(begin, pos_ - begin);
}

void StateReader::expect(std::string_view word) {
  const std::string_view t = token("a keyword");
  if (t != word) {
    fail("found '" + std::string(t) + "', expected '" + std::string(word) + "'");
  }
}

std::uint64_t StateReader::u64() {
  const std::string_view t = token("an integer");
  std::uint64_t value = 0;
  const std::from_chars_result r = std::from_chars(t.data(), t.data() + t.size(), value);
  if (r.ec != std::errc{} || r.ptr != t.data() + t.size()) {
    fail("found '" + std::string(t) + "', expected a non-negative integer");
  }
  return value;
}

double StateReader::real() {
  const std::string_view t = token("a number");
  double value = 0.0;
  const std::from_chars_result r =
      std::from_chars(t.data(), t.data() + t.size(), value, std::chars_format::hex);
  if (r.ec != std::errc{} || r.ptr != t.data() + t.size()) {
    fail("found '" + std::string(t) + "', expected a hexadecimal floating-point number");
  }
  return value;
}

std::vector<double> StateReader::reals(std::size_t expected_size) {
  const std::uint64_t n = u64();
  if (expected_size != SIZE_MAX && n != expected_size) {
    fail(std::to_string(n) + " values, expected " + std::to_string(expected_size));
  }
  if (n > text_.size()) {
    fail(std::to_string(n) + " values cannot fit in the text");
  }
  std::vector<double> values(static_cast<std::size_t>(n));
  for (double& v : values) {
    v = real();
  }
  return values;
}

std::string StateReader::text() {
  const std::uint64_t n = u64();
  if (pos_ >= text_.size() || text_[pos_] != ' ' || n > text_.size() - pos_ - 1) {
    fail("a nested text of " + std::to_string(n) + " characters does not fit");
  }
  ++pos_;
  std::string value(text_.substr(pos_, static_cast<std::size_t>(n)));
  pos_ += static_cast<std::size_t>(n);
  return value;
}

void StateReader::finish() const {
  for (std::size_t i = pos_; i < text_.size(); ++i) {
    if (text_[i] != ' ' && text_[i] != '\n') {
      throw std::invalid_argument(where_ + ": malformed state: trailing characters at "
                                  + std::to_string(i));
    }
  }
}

}  // namespace ite::qd::detail
