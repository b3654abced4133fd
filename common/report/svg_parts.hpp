#pragma once
// Internal to the lsp-bench report writers: the pieces every hand-written SVG uses.

#include <cstddef>
#include <filesystem>
#include <string>

namespace lsp::report {

/// Text with &, <, > and " escaped for XML.
std::string xml_escape(const std::string& s);
/// A pixel coordinate, one decimal.
std::string num(double v);
/// A tick or bar label: 3 significant digits, "NA" for NaN.
std::string label(double v);
/// Colour-blind-safe palette (Okabe–Ito), cycled.
const char* colour(std::size_t i);
/// Writes the text to a temporary file next to `file` and renames it; throws std::runtime_error naming it.
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace lsp::report
