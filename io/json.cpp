#include "quadzip/io/json.h"

#include <charconv>
#include <cmath>

namespace quadzip::io {

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out += "0123456789abcdef"[c >> 4];
          out += "0123456789abcdef"[c & 15];
        } else {
          out += ch;  // UTF-8 passes through; other bytes are the file name's own
        }
    }
  }
  return out + "\"";
}

#if !(defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L)
namespace {

std::string exact_fixed(double value, int decimals, bool trim) {
  __extension__ typedef unsigned __int128 u128;
  const bool negative = std::signbit(value);
  int e = 0;
  const double m = std::frexp(std::fabs(value), &e);  // value = m * 2^e, m in [0.5, 1)
  const uint64_t mantissa = uint64_t(std::ldexp(m, 53));
  e -= 53;
  u128 scaled = mantissa;
  for (int i = 0; i < decimals; ++i) scaled *= 10;  // < 2^53 * 10^9 < 2^83
  u128 q;
  if (e >= 0) {
    q = scaled << e;
  } else if (-e >= 100) {
    q = 0;  // far below half a unit of the last place
  } else {
    q = scaled >> -e;
    const u128 rest = scaled & ((u128(1) << -e) - 1), half = u128(1) << (-e - 1);
    if (rest > half || (rest == half && (q & 1))) ++q;
  }
  std::string digits;
  do {
    digits.insert(digits.begin(), char('0' + int(q % 10)));
    q /= 10;
  } while (q);
  if (int(digits.size()) <= decimals) digits.insert(0, size_t(decimals + 1 - int(digits.size())), '0');
  std::string out = (negative ? "-" : "") + digits.substr(0, digits.size() - size_t(decimals));
  std::string fraction = digits.substr(digits.size() - size_t(decimals));
  if (trim)
    while (!fraction.empty() && fraction.back() == '0') fraction.pop_back();
  return fraction.empty() ? out : out + "." + fraction;
}

}  // namespace
#endif

std::string json_number(double value, int decimals) {
  if (!std::isfinite(value)) return "null";
  char buf[64];
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
  const auto r = decimals < 0 ? std::to_chars(buf, buf + sizeof buf, value)
                              : std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  return std::string(buf, r.ptr);
#else  // no floating-point to_chars (emscripten's libc++), and no printf either (it would
       // bring long-double arithmetic into the WebAssembly decoder): the exact decimal
       // rounding, ties to even, as to_chars does it, for |value| < 2^60; the shortest form is
       // approximated by 9 decimals without trailing zeros.
  (void)buf;
  return exact_fixed(value, decimals < 0 ? 9 : decimals, decimals < 0);
#endif
}

JsonObject& JsonObject::add(std::string_view key, std::string_view value) { return raw(key, json_string(value)); }

JsonObject& JsonObject::add(std::string_view key, double value, int decimals) {
  return raw(key, json_number(value, decimals));
}

JsonObject& JsonObject::raw(std::string_view key, std::string_view json) {
  if (!body_.empty()) body_ += ", ";
  body_ += json_string(key);
  body_ += ": ";
  body_ += json;
  return *this;
}

}  // namespace quadzip::io
