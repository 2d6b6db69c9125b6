// Line reading for the text file formats (SDPA, edge lists): one rule for line ends and the
// byte-order mark, so that every reader accepts the same files.
#pragma once
#include <istream>
#include <string>

namespace coevo {

/// Reads one line of `in` into `line` (without its end) and returns false at the end of the input.
/// "\n", "\r\n" and a lone "\r" (old Mac files) all end a line. When `first` is true a UTF-8
/// byte-order mark at the start of the line is dropped (editors on Windows write one).
inline bool read_text_line(std::istream& in, std::string& line, bool first) {
  line.clear();
  bool any = false;
  for (int ch; (ch = in.get()) != std::char_traits<char>::eof();) {
    any = true;
    if (ch == '\n') break;
    if (ch == '\r') {
      if (in.peek() == '\n') in.get();
      break;
    }
    line.push_back(static_cast<char>(ch));
  }
  if (!any) return false;
  if (first && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
  return true;
}

}  // namespace coevo
