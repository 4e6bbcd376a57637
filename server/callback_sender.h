#pragma once
//! Job-end callbacks: when a job that was given a `callback_url` finishes, its status JSON is POSTed there
//! from one background thread (never from a worker), signed with the server's --callback-secret as
//! `X-Unfold-Signature: sha256=<hex HMAC-SHA256 of the body>`, with a timeout per attempt and a few retries
//! with exponential backoff. Deliveries are best effort: pending ones are dropped when the server stops.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "common/result.h"

namespace unfold::server {

//! Checks a client-given callback URL: http:// or https://, a host, at most 2048 printable ASCII
//! characters without spaces, an optional numeric port. invalid_argument (pointer "/callback_url") if not.
Status check_callback_url(std::string_view url);

//! "sha256=" + the lowercase hex HMAC-SHA256 of `body` keyed with `secret` (OpenSSL).
std::string callback_signature(std::string_view secret, std::string_view body);

struct CallbackOptions {
  std::string secret;                            //!< HMAC key; empty: no X-Unfold-Signature header
  std::chrono::milliseconds timeout{5000};       //!< connect and read timeout of one attempt
  int attempts = 4;                              //!< tries per delivery (the first plus retries)
  std::chrono::milliseconds first_backoff{500};  //!< wait before the first retry; doubled each retry
  //! deliveries that may wait for the thread (one slow receiver delays the others); more are dropped
  std::size_t max_pending = 4096;
};

class CallbackSender {
 public:
  explicit CallbackSender(CallbackOptions options);
  ~CallbackSender();  //!< stop()
  CallbackSender(const CallbackSender&) = delete;
  CallbackSender& operator=(const CallbackSender&) = delete;

  //! Queues one delivery of `body` (a job status JSON) for `url`; returns at once. Dropped (and counted as
  //! abandoned) when max_pending deliveries wait already or the sender has stopped.
  void send(std::string url, std::string job_id, std::string body);

  //! Ends the thread: first waits up to `grace` for the pending deliveries, then the attempt under way
  //! finishes (bounded by the timeout) and what is left, retries included, is dropped.
  void stop(std::chrono::milliseconds grace = std::chrono::milliseconds(0));

  //! Deliveries that got a 2xx answer / that gave up after every attempt (for tests and logs).
  int delivered() const;
  int abandoned() const;

 private:
  struct Delivery {
    std::string url;
    std::string job_id;
    std::string body;
  };
  void loop();
  bool attempt(const Delivery& delivery) const;
  //! Waits `delay` unless stopped first; false when stopped.
  bool pause(std::chrono::milliseconds delay);

  CallbackOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;  //!< signalled when a delivery ends (stop's grace waits on it)
  std::deque<Delivery> pending_;
  bool busy_ = false;  //!< a delivery is being attempted
  bool stopping_ = false;
  int delivered_ = 0;
  int abandoned_ = 0;
  std::thread thread_;
};

}  // namespace unfold::server
