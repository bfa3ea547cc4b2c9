// radiosity/util/parse.h — the one number parser of beamrad. Every reader
// (OBJ/MTL, PLY/OFF, MGF, sensor CSV) and every option (--workplane,
// --camera, --max-memory, …) reads its numbers here, and names the file:line
// or the option in its own error message.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace beamrad {

/// A whole decimal number: [+-]digits[.digits][(e|E)[+-]digits], surrounding
/// blanks (space, tab, CR) ignored; it must be finite. No hex, "inf" or "nan"
/// (which strtod and tinyobjloader would take). A value too small for a
/// double reads as 0 or a subnormal; one too large is rejected. False (and
/// *out untouched) when `text` is not such a number.
bool ParseDecimal(std::string_view text, double* out);

/// A whole decimal integer [+-]digits in the range of long long, blanks ignored.
bool ParseInteger(std::string_view text, long long* out);

/// "a,b,c" → {"a", "b", "c"} (empty fields kept).
std::vector<std::string> SplitCommas(std::string_view text);

}  // namespace beamrad
