// The sanitizer build's leak check once every test has run, before the static destructors:
// at exit TBB's and Embree's worker threads wind down while LeakSanitizer's tracer stops the
// world, and the tracer then dies now and then ("Tracer caught signal 11", a failed test whose
// body passed; docs/reliability.md). In an ordinary build this does nothing.
#include <gtest/gtest.h>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>

namespace {
class LeakCheckAtEnd : public ::testing::Environment {
 public:
  // The at-exit check does not run after this one (LeakSanitizer checks once).
  void TearDown() override { __lsan_do_leak_check(); }
};
const auto* const kRegistered = ::testing::AddGlobalTestEnvironment(new LeakCheckAtEnd);
}  // namespace
#endif
