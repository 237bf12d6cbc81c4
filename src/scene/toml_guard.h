#pragma once
// A guard in front of toml++ (Debian's 3.3.0): its Unicode whitespace test reaches
// TOML_UNREACHABLE (undefined behaviour) for some non-ASCII code points wherever it looks for
// whitespace: after a value, between tokens, at the start of a document, after a line-ending
// backslash in a multi-line string (marzer/tomlplusplus #190, #295; found here by the scene
// fuzzer, docs/reliability.md). TOML 1.0 allows non-ASCII text only inside strings and
// comments, so the guard refuses it anywhere else, and refuses text that is not UTF-8, before
// toml++ sees it. A valid scene passes unchanged.
#include <string_view>

namespace fss::detail {

// Throws InputError "NAME:LINE:COLUMN: ..." for the first byte that toml++ must not see.
void check_toml_text(std::string_view text, std::string_view name);

}  // namespace fss::detail
