// XmlEscape: text made safe for XML element content and attribute values (& < > " ' as entities,
// control characters XML 1.0 forbids replaced by '?'). Shared by the SVG writer and the Cyclone
// DDS config builder. Thread-safe: a pure function.
#pragma once

#include <string>

namespace dfc {

inline std::string XmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += '?';
        } else {
          out += c;
        }
    }
  }
  return out;
}

}  // namespace dfc
