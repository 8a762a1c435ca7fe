#pragma once
// Published figures, embedded at build time from data/published/ (CMakeLists.txt: file(READ) into a
// generated source), so the numbers live only in the data files.

namespace lspbd::detail {

//! data/published/seds_lasa.json as text.
const char* published_seds_lasa_json();

}  // namespace lspbd::detail
