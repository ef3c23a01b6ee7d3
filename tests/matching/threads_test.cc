#include "matching/threads.h"

#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

namespace matchloc {
namespace {

TEST(Threads, SetsOpenCvThreads) {
  set_thread_count(1);
  EXPECT_EQ(cv::getNumThreads(), 1);
  set_thread_count(2);
  EXPECT_EQ(cv::getNumThreads(), 2);
}

}  // namespace
}  // namespace matchloc
