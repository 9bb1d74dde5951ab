// livePageAssets from the generated live_page_assets.inc (raw string literals).
#include "live/page_assets.hpp"

namespace sb::detail {
namespace {
#include "live_page_assets.inc"

std::string withToken(std::string html, const std::string& token) {
  const std::string marker = "@TOKEN@";
  for (size_t at = html.find(marker); at != std::string::npos; at = html.find(marker, at + token.size()))
    html.replace(at, marker.size(), token);
  return html;
}

}  // namespace

std::map<std::string, WebServerOptions::Asset, std::less<>> livePageAssets(const std::string& token) {
  return {{"/", {"text/html; charset=utf-8", withToken(kLiveIndexHtml, token)}},
          {"/live.js", {"text/javascript; charset=utf-8", kLiveJs}},
          {"/live.css", {"text/css; charset=utf-8", kLiveCss}},
          {"/chart.min.js", {"text/javascript; charset=utf-8", kChartMinJs}}};
}

}  // namespace sb::detail
