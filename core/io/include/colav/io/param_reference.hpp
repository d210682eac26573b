#pragma once

#include <string>
#include <string_view>

namespace colav::io {

/// The first line of the reference: says it is generated, and by what.
inline constexpr std::string_view kParamReferenceNotice =
    "<!-- Generated from core::parameterTable() by `colav-sim params --reference` "
    "(cmake --build build --target param-reference). Do not edit by hand. -->";

/// The parameter reference as Markdown: every row of core::parameterTable(), grouped as in the
/// table, with its default (core::Params{}), range, unit and description; enums list their
/// choices, and the sectors' notation is explained. resources/guide/parameters.md is this text.
[[nodiscard]] std::string paramReferenceMarkdown();

}  // namespace colav::io
