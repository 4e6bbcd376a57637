#include "redis_client.h"

#include <hiredis/hiredis.h>

#include <charconv>

namespace unfold::server {
namespace {

Result<int> parse_number(std::string_view text, int lo, int hi, std::string_view what, std::string_view url) {
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || value < lo || value > hi)
    return fail(Errc::invalid_argument, "--redis: the " + std::string(what) + " of '" + std::string(url) +
                                            "' must be an integer in [" + std::to_string(lo) + ", " +
                                            std::to_string(hi) + "]");
  return value;
}

timeval to_timeval(std::chrono::milliseconds ms) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
  return tv;
}

RedisReply convert(const redisReply& reply) {
  RedisReply out;
  switch (reply.type) {
    case REDIS_REPLY_INTEGER:
      out.type = RedisReply::Type::integer;
      out.integer = reply.integer;
      break;
    case REDIS_REPLY_STRING:
    case REDIS_REPLY_STATUS:
      out.type = RedisReply::Type::text;
      out.text.assign(reply.str, reply.len);
      break;
    case REDIS_REPLY_ARRAY:
      out.type = RedisReply::Type::array;
      for (std::size_t i = 0; i < reply.elements; ++i) out.elements.push_back(convert(*reply.element[i]));
      break;
    default:
      break;  // nil
  }
  return out;
}

}  // namespace

Result<RedisUrl> parse_redis_url(std::string_view url) {
  constexpr std::string_view kScheme = "redis://";
  if (!url.starts_with(kScheme))
    return fail(Errc::invalid_argument,
                "--redis: '" + std::string(url) + "' is not a redis://host[:port][/db] URL");
  std::string_view rest = url.substr(kScheme.size());
  RedisUrl out;
  if (const auto slash = rest.find('/'); slash != std::string_view::npos) {
    auto db = parse_number(rest.substr(slash + 1), 0, 1 << 20, "database number", url);
    if (!db) return std::unexpected(db.error());
    out.db = *db;
    rest = rest.substr(0, slash);
  }
  if (rest.find('@') != std::string_view::npos)
    return fail(Errc::invalid_argument, "--redis: user names and passwords in the URL are not supported");
  std::string_view host = rest;
  std::string_view port;
  if (rest.starts_with('[')) {  // [IPv6]:port
    const auto close = rest.find(']');
    if (close == std::string_view::npos)
      return fail(Errc::invalid_argument, "--redis: unterminated '[' in '" + std::string(url) + "'");
    host = rest.substr(1, close - 1);
    const std::string_view after = rest.substr(close + 1);
    if (!after.empty() && !after.starts_with(':'))
      return fail(Errc::invalid_argument, "--redis: unexpected text after ']' in '" + std::string(url) + "'");
    if (!after.empty()) port = after.substr(1);
  } else if (const auto colon = rest.rfind(':'); colon != std::string_view::npos) {
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
    if (port.empty())
      return fail(Errc::invalid_argument, "--redis: empty port in '" + std::string(url) + "'");
  }
  if (host.empty()) return fail(Errc::invalid_argument, "--redis: no host in '" + std::string(url) + "'");
  out.host = std::string(host);
  if (!port.empty()) {
    auto number = parse_number(port, 1, 65535, "port", url);
    if (!number) return std::unexpected(number.error());
    out.port = *number;
  }
  return out;
}

Result<std::unique_ptr<RedisClient>> RedisClient::connect(const RedisUrl& url, const Options& options) {
  std::unique_ptr<RedisClient> client(new RedisClient(url, options));
  std::lock_guard lock(client->mutex_);
  UNFOLD_RETURN_IF_ERROR(client->reconnect());
  return client;
}

RedisClient::~RedisClient() {
  std::lock_guard lock(mutex_);
  drop();
}

void RedisClient::drop() {
  if (context_) redisFree(context_);
  context_ = nullptr;
}

Status RedisClient::reconnect() {
  drop();
  const std::string where = url_.host + ":" + std::to_string(url_.port);
  redisContext* context = redisConnectWithTimeout(url_.host.c_str(), url_.port, to_timeval(options_.timeout));
  if (!context) return fail(Errc::internal, "redis: cannot allocate a connection to " + where);
  if (context->err) {
    const std::string reason = context->errstr;
    redisFree(context);
    return fail(Errc::internal, "redis: cannot connect to " + where + ": " + reason);
  }
  redisSetTimeout(context, to_timeval(options_.timeout));
  context_ = context;
  if (url_.db == 0) return {};
  const std::string db = std::to_string(url_.db);
  const char* argv[] = {"SELECT", db.c_str()};
  const std::size_t lengths[] = {6, db.size()};
  auto* reply = static_cast<redisReply*>(redisCommandArgv(context_, 2, argv, lengths));
  const bool ok = reply && reply->type != REDIS_REPLY_ERROR;
  const std::string reason = reply && reply->type == REDIS_REPLY_ERROR ? reply->str : "no reply";
  if (reply) freeReplyObject(reply);
  if (ok) return {};
  drop();
  return fail(Errc::internal, "redis: SELECT " + db + " on " + where + " failed: " + reason);
}

Result<RedisReply> RedisClient::command(const std::vector<std::string>& args) {
  if (args.empty()) return fail(Errc::internal, "redis: an empty command");
  std::lock_guard lock(mutex_);
  if (!context_) UNFOLD_RETURN_IF_ERROR(reconnect());
  std::vector<const char*> argv;
  std::vector<std::size_t> lengths;
  for (const std::string& arg : args) {
    argv.push_back(arg.data());
    lengths.push_back(arg.size());
  }
  auto* reply = static_cast<redisReply*>(
      redisCommandArgv(context_, static_cast<int>(args.size()), argv.data(), lengths.data()));
  if (!reply) {
    const std::string reason = context_->errstr;
    drop();  // the connection is unusable after an I/O error; the next command reconnects
    return fail(Errc::internal, "redis: " + args[0] + " failed: " + reason);
  }
  if (reply->type == REDIS_REPLY_ERROR) {
    const std::string reason(reply->str, reply->len);
    freeReplyObject(reply);
    return fail(Errc::internal, "redis: " + args[0] + ": " + reason);
  }
  RedisReply out = convert(*reply);
  freeReplyObject(reply);
  return out;
}

}  // namespace unfold::server
