// A check of an OpenEXR file's headers before OpenEXR's C++ API reads them: that API allocates
// each attribute's declared size before reading its value, so a 1 KB file that declares a 2 GB
// string attribute took 2 GB (found by the EXR fuzzer, OpenEXR 3.1.5).
#pragma once

#include <string>

namespace hdrcast {

// Whether every attribute of every header (each part's, for a multi-part file) lies within the
// file; false with why (the attribute, its size and the file's) if one does not, or if the
// headers are not whole.
bool exr_attributes_fit(const std::string& path, std::string& why);

}  // namespace hdrcast
