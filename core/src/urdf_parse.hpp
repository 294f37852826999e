#pragma once
// Private to core: the URDF XML guard and parser behind load_urdf (urdf_parse.cpp). Text is
// bounded first (no NUL, element depth and attribute shapes checked by a scan of its own, joint
// cycles refused), then parsed by urdfdom on a thread with a stack sized for that depth, with
// urdfdom's console messages captured into the error.

#include <urdf_parser/urdf_parser.h>

#include <string>
#include <string_view>

#include "slithers/core/result.hpp"

namespace slithers::model::detail {

/// A UTF-8 byte order mark some editors write before the XML declaration.
inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

/// urdfdom's model of `xml`, or INVALID_ARGUMENT "urdf: malformed URDF: ..." naming what is wrong.
Result<urdf::ModelInterfaceSharedPtr> parse_urdf_xml(const std::string& xml);

}  // namespace slithers::model::detail
