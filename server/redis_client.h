#pragma once
//! A thin, thread-safe wrapper over one synchronous hiredis connection: commands in, simplified replies or
//! Error values out (nothing throws). After an I/O failure the connection is dropped and the next command
//! reconnects, so a Redis restart costs the commands sent while it was down, not the process. A failed
//! command is never retried here: the caller knows whether it is safe to repeat.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"

struct redisContext;

namespace unfold::server {

//! Where Redis is: redis://host[:port][/db].
struct RedisUrl {
  std::string host;  //!< a host name or IPv4 address ([v6] in brackets)
  int port = 6379;   //!< 1..65535
  int db = 0;        //!< the logical database SELECTed after connecting, 0..15 by Redis' default config
};

//! Parses redis://host[:port][/db]; invalid_argument naming what is wrong otherwise (other schemes, user
//! info, an empty host, a bad port or db).
Result<RedisUrl> parse_redis_url(std::string_view url);

//! One reply, with RESP2's types folded together: status and bulk strings are both `text`.
struct RedisReply {
  enum class Type { nil, integer, text, array };
  Type type = Type::nil;
  long long integer = 0;
  std::string text;
  std::vector<RedisReply> elements;

  bool is_nil() const { return type == Type::nil; }
};

class RedisClient {
 public:
  struct Options {
    //! bounds connecting and every command's socket I/O; a blocking command's own timeout must be shorter
    std::chrono::milliseconds timeout{5000};
  };

  //! Connects (and SELECTs the db); internal error with a one-line reason when Redis cannot be reached.
  static Result<std::unique_ptr<RedisClient>> connect(const RedisUrl& url, const Options& options);
  ~RedisClient();
  RedisClient(const RedisClient&) = delete;
  RedisClient& operator=(const RedisClient&) = delete;

  //! Sends one command (its arguments binary-safe) and waits for the reply. Redis error replies and I/O
  //! failures are internal errors whose message starts with "redis: ".
  Result<RedisReply> command(const std::vector<std::string>& args);

  const RedisUrl& url() const { return url_; }

 private:
  RedisClient(RedisUrl url, const Options& options) : url_(std::move(url)), options_(options) {}
  Status reconnect();  //!< with mutex_ held
  void drop();         //!< with mutex_ held

  RedisUrl url_;
  Options options_;
  std::mutex mutex_;
  redisContext* context_ = nullptr;
};

}  // namespace unfold::server
