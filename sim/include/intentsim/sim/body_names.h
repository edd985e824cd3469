#pragma once
// The rule for body names (scene files, scene.xml) and how values are echoed in error messages.

#include <string>

namespace intentsim::sim {

/// Why `name` cannot name a body, or "" when it can: 1 to 32 bytes (a segment label holds 32) of
/// letters, digits, `_`, `-` and `.`, not `null` (the label of frames without a pick). With
/// `scene_body`, not `goggles` either (the eye tracker's body, which a recording adds).
std::string BodyNameProblem(const std::string& name, bool scene_body);

/// `text` for an error message: at most 60 bytes (longer is cut, with its length said), bytes
/// outside printable ASCII as `\xHH`.
std::string EchoValue(const std::string& text);

}  // namespace intentsim::sim
