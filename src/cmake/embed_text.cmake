# cmake -DIN=file -DOUT=header -DNAME=identifier -P embed_text.cmake: writes IN's text into OUT
# as `inline constexpr std::string_view NAME`, a raw string, at build time. The lesson page
# (src/cli/lesson_page.html) stays an HTML file that a browser and an editor can open.
file(READ "${IN}" text)
set(delimiter "LIQUEFY_EMBED")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains )${delimiter}\", which would end the raw string early")
endif()
get_filename_component(name "${IN}" NAME)
file(WRITE "${OUT}.tmp"
  "// Generated from ${name} by src/cmake/embed_text.cmake at build time: do not edit.\n"
  "#pragma once\n#include <string_view>\n"
  "inline constexpr std::string_view ${NAME} = R\"${delimiter}(${text})${delimiter}\";\n")
# Replace only on a change, so that an unchanged page recompiles nothing.
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
