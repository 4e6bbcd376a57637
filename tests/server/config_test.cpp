// Command-line parsing of unfold-server.
#include "server/config.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <thread>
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
  EXPECT_EQ(cl->config.threads_per_job, 0);  // the workers share the cores
}

TEST(Config, ThreadsPerJobDefaultToTheCoresSharedByTheWorkers) {
  EXPECT_EQ(lone_job_threads(), std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  auto given = parse({"--workers", "2", "--threads-per-job=3"});
  ASSERT_TRUE(given) << given.error().message;
  EXPECT_EQ(given->config.threads_per_job, 3);
  EXPECT_FALSE(parse({"--threads-per-job", "-1"}));
  EXPECT_FALSE(parse({"--threads-per-job", "300"}));
  EXPECT_NE(usage().find("--threads-per-job"), std::string::npos);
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

TEST(Config, OperationalFlagsParse) {
  auto cl = parse({"--max-triangles",
                   "1000",
                   "--job-timeout-s=5",
                   "--max-uploads",
                   "2",
                   "--result-ttl-s",
                   "60",
                   "--shutdown-grace-s",
                   "3",
                   "--api-keys-file",
                   "/k",
                   "--tls-cert",
                   "c.pem",
                   "--tls-key",
                   "k.pem",
                   "--cors-origin",
                   "https://a.example",
                   "--redis",
                   "redis://r",
                   "--quiet"});
  ASSERT_TRUE(cl) << cl.error().message;
  EXPECT_EQ(cl->config.max_triangles, 1000u);
  EXPECT_EQ(cl->config.job_timeout_s, 5);
  EXPECT_EQ(cl->config.max_uploads, 2);
  EXPECT_EQ(cl->config.result_ttl_s, 60);
  EXPECT_EQ(cl->config.shutdown_grace_s, 3);
  EXPECT_EQ(cl->config.api_keys_file, "/k");
  EXPECT_EQ(cl->config.tls_cert, "c.pem");
  EXPECT_EQ(cl->config.tls_key, "k.pem");
  EXPECT_EQ(cl->config.cors_origin, "https://a.example");
  EXPECT_EQ(cl->config.redis_url, "redis://r");
  EXPECT_FALSE(cl->config.log_requests);
  auto half_tls = parse({"--tls-cert", "c.pem"});
  ASSERT_FALSE(half_tls);
  EXPECT_NE(half_tls.error().message.find("--tls-key"), std::string::npos);
  for (const char* bad : {"--max-triangles=0", "--job-timeout-s=-1", "--max-uploads=0", "--result-ttl-s=x"}) {
    std::vector<std::string_view> args = {bad};
    EXPECT_FALSE(parse(args)) << bad;
  }
}

TEST(Config, EnvironmentFillsFlagsAndTheCommandLineWins) {
  const std::map<std::string, std::string, std::less<>> vars = {{"UNFOLD_MAX_BODY_MB", "3"},
                                                                {"UNFOLD_QUEUE_SIZE", "7"},
                                                                {"UNFOLD_SHUTDOWN_GRACE_S", "9"},
                                                                {"UNFOLD_API_KEYS", " a , b,,c "}};
  const Environment env = [&](std::string_view name) -> std::optional<std::string> {
    const auto it = vars.find(name);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  };
  std::vector<std::string_view> args = {"--queue-size", "11"};
  auto cl = parse_command_line(args, env);
  ASSERT_TRUE(cl) << cl.error().message;
  EXPECT_EQ(cl->config.max_body_bytes, 3u << 20);
  EXPECT_EQ(cl->config.queue_size, 11u);  // the flag wins
  EXPECT_EQ(cl->config.shutdown_grace_s, 9);
  EXPECT_EQ(cl->config.api_keys, (std::vector<std::string>{"a", "b", "c"}));
  const Environment bad = [](std::string_view name) -> std::optional<std::string> {
    if (name == "UNFOLD_PORT") return "eighty";
    return std::nullopt;
  };
  auto refused = parse_command_line(std::span<const std::string_view>(), bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("UNFOLD_PORT"), std::string::npos);
}

TEST(Config, HelpDocumentsTheOperationalFlagsAndTheEnvironment) {
  const std::string text = usage();
  for (const char* flag :
       {"--max-triangles", "--job-timeout-s", "--max-uploads", "--result-ttl-s", "--shutdown-grace-s",
        "--api-keys-file", "--tls-cert", "--tls-key", "--cors-origin", "--redis", "UNFOLD_MAX_BODY_MB",
        "UNFOLD_API_KEYS", "/readyz", "/metrics"})
    EXPECT_NE(text.find(flag), std::string::npos) << flag;
}

TEST(Config, ApiKeyFilesSkipBlanksAndComments) {
  const auto path = std::filesystem::temp_directory_path() / "unfold-config-test-keys.txt";
  {
    std::ofstream out(path);
    out << "# comment\n  key-one  \n\nkey-two\n";
  }
  auto keys = read_api_keys(path);
  ASSERT_TRUE(keys) << keys.error().message;
  EXPECT_EQ(*keys, (std::vector<std::string>{"key-one", "key-two"}));
  std::filesystem::remove(path);
  EXPECT_FALSE(read_api_keys(path));
}

}  // namespace
}  // namespace unfold::server
