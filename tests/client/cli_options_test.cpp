#include "client/cli_options.h"

#include <gtest/gtest.h>

namespace unfold::cli {
namespace {

Result<Command> parse(std::vector<const char*> args) {
  args.insert(args.begin(), "unfold");
  return parse_command_line(static_cast<int>(args.size()), args.data());
}

TEST(CliOptions, SubmitWithEveryFlag) {
  auto command = parse({"submit", "in.glb", "-o", "out.glb", "--metrics", "m.json", "--server", "http://h:1",
                        "--method", "lscm", "--resolution", "512", "--padding", "3", "--uv-set", "1"});
  ASSERT_TRUE(command) << command.error().message;
  EXPECT_EQ(command->mode, Mode::submit);
  EXPECT_EQ(command->input, "in.glb");
  EXPECT_EQ(command->output, "out.glb");
  EXPECT_EQ(command->metrics, "m.json");
  EXPECT_EQ(command->server, "http://h:1");
  EXPECT_EQ(command->options.at("resolution"), "512");
  EXPECT_EQ(command->options.at("padding"), "3");
  EXPECT_EQ(command->options.at("uv_set"), "1");
  EXPECT_EQ(command->options.at("method"), "lscm");
}

TEST(CliOptions, LocalNeedsInputAndOutput) {
  EXPECT_FALSE(parse({"local", "in.glb"}));
  EXPECT_FALSE(parse({"local", "-o", "out.glb"}));
  EXPECT_TRUE(parse({"local", "in.glb", "-o", "out.glb"}));
}

TEST(CliOptions, UnknownThingsAreErrors) {
  EXPECT_FALSE(parse({"explode", "in.glb", "-o", "x"}));
  EXPECT_FALSE(parse({"local", "in.glb", "-o", "x", "--colour", "red"}));
  EXPECT_FALSE(parse({"local", "in.glb", "-o"}));
  EXPECT_FALSE(parse({"local", "a.glb", "b.glb", "-o", "x"}));
}

TEST(CliOptions, HelpIsNotAnError) {
  auto command = parse({"--help"});
  ASSERT_TRUE(command);
  EXPECT_EQ(command->mode, Mode::help);
}

}  // namespace
}  // namespace unfold::cli
