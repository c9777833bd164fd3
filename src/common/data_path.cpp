// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/common/data_path.hpp"

#include <cstdlib>
#include <filesystem>

namespace truckmpc {

std::string dataPath(const std::string& relative) {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("TRUCKMPC_DATA_DIR")) {
    fs::path p = fs::path(env) / relative;
    if (fs::exists(p)) return p.string();
  }
  for (const char* base : {TRUCKMPC_SOURCE_DIR, TRUCKMPC_DATA_INSTALL_DIR}) {
    fs::path p = fs::path(base) / relative;
    if (fs::exists(p)) return p.string();
  }
  return relative;
}

}  // namespace truckmpc
