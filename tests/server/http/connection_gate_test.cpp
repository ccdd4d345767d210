// The gate's look at a request head (check_head) piece by piece and at once, and what a viewer
// may read of an error (without_folders).
#include "http/connection_gate.h"

#include <gtest/gtest.h>

#include <string>

#include "base/viewer_text.h"

namespace hdrcast {
namespace {

HeadCheck look(const std::string& bytes, ConnectionLimits limits = {}) {
  HeadScan scan;
  return check_head(bytes, limits, scan);
}

TEST(ConnectionGate, AHeadIsCompleteAtItsEmptyLineWithCrlfOrLf) {
  const std::string crlf = "GET / HTTP/1.1\r\nHost: a\r\n\r\nBODY";
  const HeadCheck h = look(crlf);
  EXPECT_EQ(h.verdict, HeadCheck::complete);
  EXPECT_EQ(h.start, 0u);
  EXPECT_EQ(crlf.substr(h.end), "BODY");
  const HeadCheck lf = look("\r\n\nGET / HTTP/1.0\nA: b\n\n");
  EXPECT_EQ(lf.verdict, HeadCheck::complete);
  EXPECT_EQ(lf.start, 3u) << "empty lines before the request line are passed over";
  EXPECT_EQ(look("GET / HTTP/1.1\r\nHost: a\r\n").verdict, HeadCheck::incomplete);
  EXPECT_EQ(look("\r\n\r\n").verdict, HeadCheck::incomplete) << "no request line yet";
}

TEST(ConnectionGate, EachLimitHasItsVerdictAndAByteAtATimeGivesTheSame) {
  ConnectionLimits limits;
  limits.head_bytes = 200;
  limits.line_bytes = 60;
  limits.headers = 3;
  const std::string ok = "GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\n\r\n";
  const std::string many = "GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\nD: 4\r\n\r\n";
  const std::string long_line = "GET / HTTP/1.1\r\nA: " + std::string(60, 'x') + "\r\n\r\n";
  std::string large = "GET / HTTP/1.1\r\n";
  while (large.size() < 250) large += "A: " + std::string(40, 'y') + "\r\n";
  limits.headers = 100;
  EXPECT_EQ(look(large, limits).verdict, HeadCheck::too_large);
  limits.headers = 3;
  EXPECT_EQ(look(ok, limits).verdict, HeadCheck::complete);
  EXPECT_EQ(look(many, limits).verdict, HeadCheck::too_many_headers);
  EXPECT_EQ(look(long_line, limits).verdict, HeadCheck::line_too_long);
  for (const std::string& bytes : {ok, many, long_line, large}) {
    const HeadCheck whole = look(bytes, limits);
    HeadScan scan;
    HeadCheck pieces{HeadCheck::incomplete};
    for (size_t n = 1; n <= bytes.size() && pieces.verdict == HeadCheck::incomplete; ++n)
      pieces = check_head(std::string_view(bytes).substr(0, n), limits, scan);
    EXPECT_EQ(pieces.verdict, whole.verdict) << bytes;
    EXPECT_EQ(pieces.end, whole.end) << bytes;
  }
}

TEST(ViewerText, PathsLoseTheirFoldersAndTheRestStays) {
  EXPECT_EQ(without_folders("/srv/lib/shot/0003.hdr: scanline 17 (byte 40213): run of 40"),
            "0003.hdr: scanline 17 (byte 40213): run of 40");
  EXPECT_EQ(without_folders("channel x: poster: no frame of x could be read (the last: "
                            "lib/x/0000.hdr: byte 0: not a Radiance picture)"),
            "channel x: poster: no frame of x could be read (the last: 0000.hdr: byte 0: not a "
            "Radiance picture)");
  EXPECT_EQ(without_folders("'/a/bc/d.json', \"/e/f\" and x/"), "'d.json', \"f\" and /");
  // A folder with a space is cut whole when it is known (a channel's own folders).
  EXPECT_EQ(without_folders("/home/u/My Renders/shot/0001.hdr: truncated", {"/home/u/My Renders/"}),
            "0001.hdr: truncated");
  EXPECT_EQ(without_folders("no path here"), "no path here");
}

}  // namespace
}  // namespace hdrcast
