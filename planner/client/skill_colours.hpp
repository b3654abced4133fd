#pragma once
// One colour per skill in lsp-plan's drawings: handed out in the sorted order of the skills a drawing
// can show, so that a skill keeps its colour in every drawing of a domain; grey for any other.

#include <algorithm>
#include <string>
#include <vector>

namespace lsp::planner {

class SkillColours {
 public:
  explicit SkillColours(std::vector<std::string> skills) : order_(std::move(skills)) {
    std::sort(order_.begin(), order_.end());
    order_.erase(std::unique(order_.begin(), order_.end()), order_.end());
  }
  std::string operator()(const std::string& skill) const {
    static const char* palette[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#e07b00", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
    const auto it = std::find(order_.begin(), order_.end(), skill);
    if (it == order_.end()) return "#7f7f7f";
    return palette[static_cast<std::size_t>(it - order_.begin()) % (sizeof(palette) / sizeof(palette[0]))];
  }

 private:
  std::vector<std::string> order_;
};

}  // namespace lsp::planner
