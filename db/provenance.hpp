// Build provenance, baked in at build time (cmake/WriteProvenance.cmake).
#pragma once

namespace beamride::db {
const char* tool_version();
const char* git_commit();
}  // namespace beamride::db
