#pragma once
// The live viewer's page and what it loads, embedded at build time from
// lib/src/live/page/ (Chart.js vendored there with its licence).
#include <string>

#include "live/web_server.hpp"

namespace sb::detail {

/// "/" (the page, its asset URLs carrying the token), "/live.js", "/live.css", "/chart.min.js".
std::map<std::string, WebServerOptions::Asset, std::less<>> livePageAssets(const std::string& token);

}  // namespace sb::detail
