// One operator holds the console's controls; a holder not heard from for the timeout (a closed
// tab) loses them, so a closed browser cannot lock the cell.
#include <gtest/gtest.h>

#include <thread>

#include "operator_seat.h"

namespace cellplan::console {
namespace {

using namespace std::chrono_literals;

TEST(OperatorSeat, OneHolderAtATime) {
  OperatorSeat seat(10s);
  EXPECT_FALSE(seat.held());
  EXPECT_FALSE(seat.take("")) << "no session, no seat";
  EXPECT_TRUE(seat.take("a"));
  EXPECT_TRUE(seat.take("a")) << "taking it again keeps it";
  EXPECT_FALSE(seat.take("b"));
  EXPECT_TRUE(seat.holds("a"));
  EXPECT_FALSE(seat.holds("b"));
  seat.leave("b");  // only the holder can leave it
  EXPECT_TRUE(seat.holds("a"));
  seat.leave("a");
  EXPECT_FALSE(seat.held());
  EXPECT_TRUE(seat.take("b"));
}

TEST(OperatorSeat, AHolderNotHeardFromLosesIt) {
  OperatorSeat seat(1s);
  ASSERT_TRUE(seat.take("a"));
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(seat.holds("a")) << "being heard from keeps the seat";
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(seat.take("b")) << "heard from 500 ms ago";
  std::this_thread::sleep_for(1200ms);
  EXPECT_FALSE(seat.held());
  EXPECT_FALSE(seat.holds("a"));
  EXPECT_TRUE(seat.take("b"));
}

}  // namespace
}  // namespace cellplan::console
