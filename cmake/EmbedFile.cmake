# Script mode: writes OUT, a C++ file defining intentsim::embedded::SYMBOL() with the bytes of IN
# (the array is named after SYMBOL too, so that a unity build can join several such files).
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" n)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," body "${hex}")
math(EXPR bytes "${n} / 2")
file(WRITE "${OUT}" "// Generated from ${IN}; do not edit.\n#include <string_view>\n"
  "namespace intentsim::embedded {\nnamespace {\nconstexpr unsigned char k${SYMBOL}Bytes[] = {${body} 0};\n}\n"
  "std::string_view ${SYMBOL}() {\n  return std::string_view(reinterpret_cast<const char*>(k${SYMBOL}Bytes), ${bytes});\n}\n}\n")
