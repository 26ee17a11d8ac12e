#pragma once
// JSON text for the files our tools write (results, datasets' env_args): one escaping rule.
#include <cstdio>
#include <string>
#include <string_view>

namespace aeroact::json {

// A JSON string literal holding `text` exactly (RFC 8259): quote and backslash escaped, control
// characters as \n, \t, ... or \u00XX, everything else (UTF-8 included) as it is.
inline std::string quoted(std::string_view text) {
  std::string out = "\"";
  out.reserve(text.size() + 2);
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char hex[8];
          std::snprintf(hex, sizeof hex, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += hex;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace aeroact::json
