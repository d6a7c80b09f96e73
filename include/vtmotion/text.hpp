#pragma once
// Names as bytes, written as UTF-8. Motion files carry joint names (and paths) as bytes, and real exporters
// write Windows-1252 (e.g. 0xED for 'í'). Every output that must be UTF-8 (JSON, SVG, HTML, model files,
// and the CLI's CSV and BVH) carries a name through utf8_from_bytes: valid UTF-8 is kept as it is, and each
// byte that is not part of a valid UTF-8 sequence is read as Windows-1252 (the five bytes that code page
// leaves undefined, 0x81 0x8D 0x8F 0x90 0x9D, become U+FFFD). So a name shows the same in every output,
// and the same bytes always give the same text.
#include <string>
#include <string_view>

namespace vtmotion {

// Whether `text` is well-formed UTF-8 (no overlong forms, no surrogates, nothing above U+10FFFF).
bool is_valid_utf8(std::string_view text);
// `bytes` as UTF-8 (see above); returns `bytes` unchanged when it is already valid UTF-8.
std::string utf8_from_bytes(std::string_view bytes);

}  // namespace vtmotion
