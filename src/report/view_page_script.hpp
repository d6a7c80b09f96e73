#pragma once
// The viewer page's own style, body and script (internal to view_page.cpp).
#include <string_view>

namespace vtmotion {

std::string_view view_page_style();
std::string_view view_page_body();
std::string_view view_page_script();

}  // namespace vtmotion
