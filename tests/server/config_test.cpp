// Command-line parsing of unfold-server.
#include "server/config.h"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

namespace unfold::server {
namespace {

Result<CommandLine> parse(std::vector<std::string_view> args) { return parse_command_line(args); }

TEST(Config, DefaultsMatchTheDocumentedOnes) {
  auto cl = parse({});
  ASSERT_TRUE(cl);
  EXPECT_FALSE(cl->help);
  EXPECT_EQ(cl->config.host, "127.0.0.1");
  EXPECT_EQ(cl->config.port, 8080);
  EXPECT_EQ(cl->config.data_dir, "./unfold-data");
  EXPECT_EQ(cl->config.max_body_bytes, 256u << 20);
  EXPECT_EQ(cl->config.queue_size, 64u);
  EXPECT_GE(effective_workers(cl->config), 1);
}

TEST(Config, EveryFlagIsParsedInBothForms) {
  auto cl = parse({"--host", "0.0.0.0", "--port=0", "--workers", "3", "--data-dir", "/tmp/x",
                   "--max-body-mb=2", "--queue-size", "5"});
  ASSERT_TRUE(cl) << cl.error().message;
  EXPECT_EQ(cl->config.host, "0.0.0.0");
  EXPECT_EQ(cl->config.port, 0);
  EXPECT_EQ(effective_workers(cl->config), 3);
  EXPECT_EQ(cl->config.data_dir, "/tmp/x");
  EXPECT_EQ(cl->config.max_body_bytes, 2u << 20);
  EXPECT_EQ(cl->config.queue_size, 5u);
  EXPECT_TRUE(parse({"--help"})->help);
}

TEST(Config, BadFlagsAreNamed) {
  for (const auto& args : std::vector<std::vector<std::string_view>>{{"--port", "70000"},
                                                                     {"--port", "80x"},
                                                                     {"--workers", "-1"},
                                                                     {"--max-body-mb", "0"},
                                                                     {"--queue-size", "0"},
                                                                     {"--bogus", "1"},
                                                                     {"--port"}}) {
    auto cl = parse(args);
    ASSERT_FALSE(cl) << args[0];
    EXPECT_EQ(cl.error().code, Errc::invalid_argument);
    EXPECT_NE(cl.error().message.find(args[0]), std::string::npos) << cl.error().message;
  }
}

TEST(Config, HelpDocumentsEveryFlag) {
  const std::string text = usage();
  for (const char* flag :
       {"--host", "--port", "--workers", "--data-dir", "--max-body-mb", "--queue-size", "--help"})
    EXPECT_NE(text.find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace unfold::server
