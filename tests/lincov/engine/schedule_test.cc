#include "lincov/engine/schedule.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace lincov {
namespace {

// Oracle: schedules small enough to write the expected event list by hand.
constexpr double kTei = 1000.0;  // TDB s past J2000 of the reference epoch

struct Expected {
  double t_h;
  EventKind kind;
  int number;
};

void ExpectEvents(const std::vector<Event>& got, const std::vector<Expected>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_DOUBLE_EQ(got[i].t_h, want[i].t_h) << "event " << i;
    EXPECT_DOUBLE_EQ(got[i].t, kTei + want[i].t_h * 3600.0) << "event " << i;  // 3600 s per h
    EXPECT_EQ(got[i].kind, want[i].kind) << "event " << i;
    EXPECT_EQ(got[i].number, want[i].number) << "event " << i;
  }
}

TEST(BuildSchedule, MergesBlocksAndCorrectionsInTimeOrder) {
  ScheduleConfig s;
  s.observations.push_back({2.0, 1.5, 3, ObservedBody::kMoon});   // 2, 3.5, 5 h
  s.observations.push_back({0.5, 1.0, 2, ObservedBody::kEarth});  // 0.5, 1.5 h
  s.corrections.push_back({4.0});
  s.corrections.push_back({1.0});
  const auto events = BuildSchedule(s, kTei);
  // Numbers follow the config's order (block by block, corrections as listed), times the clock.
  ExpectEvents(events, {{0.5, EventKind::kObservation, 4},
                        {1.0, EventKind::kCorrection, 2},
                        {1.5, EventKind::kObservation, 5},
                        {2.0, EventKind::kObservation, 1},
                        {3.5, EventKind::kObservation, 2},
                        {4.0, EventKind::kCorrection, 1},
                        {5.0, EventKind::kObservation, 3}});
  EXPECT_EQ(events[0].body, models::BodyChoice::kEarth);
  EXPECT_EQ(events[3].body, models::BodyChoice::kMoon);
  EXPECT_EQ(CountCorrections(events), 2);
  EXPECT_EQ(EventName(events[1]), "correction 2");
  EXPECT_EQ(EventName(events[0]), "observation 4");
}

TEST(BuildSchedule, ObservationBeforeCorrectionAtTheSameTime) {
  // The seed's convention: a correction at an observation's time uses that observation. Listed
  // either way round in time (the observation block starting at, or reaching, the correction's
  // time), the observation comes first.
  for (bool corrections_first_in_time : {false, true}) {
    ScheduleConfig s;
    s.corrections.push_back({3.0});
    s.observations.push_back({corrections_first_in_time ? 3.0 : 1.0, 2.0, 2,
                              ObservedBody::kLarger});  // 3, 5 h or 1, 3 h
    const auto events = BuildSchedule(s, kTei);
    ASSERT_EQ(events.size(), 3u);
    const std::size_t at3 = corrections_first_in_time ? 0 : 1;
    EXPECT_EQ(events[at3].kind, EventKind::kObservation);
    EXPECT_EQ(events[at3 + 1].kind, EventKind::kCorrection);
    EXPECT_DOUBLE_EQ(events[at3].t_h, 3.0);
    EXPECT_DOUBLE_EQ(events[at3 + 1].t_h, 3.0);
    EXPECT_EQ(events[at3].body, models::BodyChoice::kLarger);
  }
}

TEST(BuildSchedule, DuplicateTimesOfOneKindThrow) {
  {
    ScheduleConfig s;  // two blocks overlapping at 4 h
    s.observations.push_back({2.0, 2.0, 2, ObservedBody::kLarger});
    s.observations.push_back({4.0, 1.0, 1, ObservedBody::kEarth});
    try {
      BuildSchedule(s, kTei);
      ADD_FAILURE() << "duplicate observation times accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("observation"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("4.0"), std::string::npos) << e.what();
    }
  }
  {
    ScheduleConfig s;
    s.corrections.push_back({7.0});
    s.corrections.push_back({7.0});
    EXPECT_THROW(BuildSchedule(s, kTei), std::invalid_argument);
  }
  {
    ScheduleConfig s;  // the same times in different kinds are fine
    s.corrections.push_back({7.0});
    s.observations.push_back({7.0, 1.0, 1, ObservedBody::kLarger});
    EXPECT_NO_THROW(BuildSchedule(s, kTei));
  }
}

TEST(BuildSchedule, EmptyScheduleIsEmpty) {
  EXPECT_TRUE(BuildSchedule(ScheduleConfig{}, kTei).empty());
  EXPECT_EQ(CountCorrections({}), 0);
}

}  // namespace
}  // namespace lincov
