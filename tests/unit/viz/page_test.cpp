// The replay page's fixed parts (lib/viz/page): every element the script looks up exists in the body (or is the
// data block replay_page.cpp adds), nothing can close a <script> or <style> early, the error trap records on
// <html data-errors>, and the script answers #frame=N on #probe.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "viz/page.hpp"

using namespace wh::viz;

TEST(VizPage, EveryElementTheScriptUsesIsInTheBody) {
  const std::string script = page_script(), body = page_body();
  std::set<std::string> ids;
  const std::regex lookup("getElementById\\('([A-Za-z0-9_-]+)'\\)");
  for (std::sregex_iterator it(script.begin(), script.end(), lookup), end; it != end; ++it) ids.insert((*it)[1]);
  EXPECT_GE(ids.size(), 7u);
  for (const std::string& id : ids) {
    if (id == "replay-data") continue;  // the data block, written by replay_page.cpp around these parts
    EXPECT_NE(body.find("id=\"" + id + "\""), std::string::npos) << "#" << id << " is not in the body";
  }
  EXPECT_TRUE(ids.count("replay-data"));
}

TEST(VizPage, NoPartClosesItsElementEarly) {
  for (const char* part : {page_style(), page_error_trap(), page_script()}) {
    const std::string s = part;
    EXPECT_FALSE(s.empty());
    EXPECT_EQ(s.find("</script"), std::string::npos);
    EXPECT_EQ(s.find("</style"), std::string::npos);
  }
  EXPECT_EQ(std::string(page_body()).find("<script"), std::string::npos);
}

TEST(VizPage, TheTrapRecordsErrorsAndTheScriptReportsFrames) {
  const std::string trap = page_error_trap(), script = page_script();
  EXPECT_NE(trap.find("data-errors"), std::string::npos);
  EXPECT_NE(trap.find("error"), std::string::npos);
  EXPECT_NE(script.find("location.hash"), std::string::npos);
  for (const char* attr : {"data-frame", "data-t", "data-base-pos", "data-painted"})
    EXPECT_NE(script.find(attr), std::string::npos) << attr;
}
