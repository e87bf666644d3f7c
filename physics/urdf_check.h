// SPDX-License-Identifier: BSD-3-Clause
// Strict reading of a URDF's XML before urdfdom sees it.
//
// urdfdom drops some malformed elements without failing: an <inertial> whose mass is "abc" or "nan", or
// whose origin is "nan", leaves the link with no inertial at all (the model then runs with the wrong
// inertia). check_urdf_xml walks the XML itself (tinyxml2, the parser urdfdom uses) and checks every
// numeric attribute of the elements URDF defines: the right count of finite numbers, and the sign the
// quantity needs (masses and inertia diagonals >= 0, geometry sizes > 0, limits' effort and velocity >= 0).
// Errors are phd::InputError, one line naming the file, the line, the link or joint and the element:
//   "rod.urdf:12: link 'rod' <inertial><mass value>: expected a finite number >= 0, got \"abc\""
#pragma once

#include <string>

namespace phd::physics {

// Throws InputError on the first malformed element. text: the file's content; path names it in messages.
void check_urdf_xml(const std::string& text, const std::string& path);

}  // namespace phd::physics
