// TimeSensor (ISO/IEC 14772-1 6.50 and the time-dependent node rules of 4.6.9) on the runtime's
// caller-driven clock: each rule with the events it sends.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "hanim/runtime/runtime.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::runtime {
namespace {

// A TimeSensor routed into a ScalarInterpolator whose value is its fraction (key = keyValue),
// and a Transform that records isActive as its scale x, so each step's sent events can be read.
struct Sensor {
  vrml::ParseResult parsed;
  std::unique_ptr<Runtime> rt;
  const vrml::Node* ts = nullptr;
  std::vector<std::string> log;  // per step: the eventOuts sent, "name=value"

  explicit Sensor(const std::string& fields) {
    parsed = vrml::parse_string("#VRML V2.0 utf8\nDEF T TimeSensor { " + fields + " }\n", "t.wrl");
    EXPECT_TRUE(parsed.ok());
    rt = std::make_unique<Runtime>(*parsed.scene);
    ts = parsed.scene->roots()[0];
  }
  double d(const char* f) const { return std::get<double>(*rt->value(ts, f)); }
  float fraction() const { return std::get<float>(*rt->value(ts, "fraction_changed")); }
  bool active() const { return std::get<bool>(*rt->value(ts, "isActive")); }
  // Steps to `now`; true when the sensor sent anything (it is then in changed()? no: eventOuts
  // are not fields; "time" is sent whenever it runs, so compare it).
  bool step(double now) {
    const double before = d("time");
    const bool was = active();
    rt->advance(now);
    return d("time") != before || active() != was;
  }
};

TEST(TimeSensor, ALoopingSensorIsActiveAtLoad) {
  Sensor s("loop TRUE cycleInterval 2");
  EXPECT_TRUE(s.step(0));
  EXPECT_TRUE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0);  // at startTime
  EXPECT_EQ(s.d("cycleTime"), 0);
  s.step(0.5);
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  EXPECT_EQ(s.d("time"), 0.5);
  s.step(1);
  EXPECT_FLOAT_EQ(s.fraction(), 0.5f);
  s.step(2);
  EXPECT_FLOAT_EQ(s.fraction(), 1);  // the end of a cycle is 1 ...
  EXPECT_EQ(s.d("cycleTime"), 2);    // ... and the next one begins at the same instant
  s.step(3);
  EXPECT_FLOAT_EQ(s.fraction(), 0.5f);
  EXPECT_EQ(s.d("cycleTime"), 2);
  s.step(100.5);
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  EXPECT_EQ(s.d("time"), 100.5);
  EXPECT_TRUE(s.active());
}

TEST(TimeSensor, TheLoadIsNotATick) {
  // Active at read time, in the cycle it is in (isActive and cycleTime at load), but its time
  // events start at the first tick after the load: the load's picture is the world as read.
  Sensor s("loop TRUE startTime 1 cycleInterval 2");
  EXPECT_TRUE(s.step(10.5));
  EXPECT_TRUE(s.active());
  EXPECT_EQ(s.d("cycleTime"), 9);
  EXPECT_EQ(s.d("time"), 0);         // not sent
  EXPECT_FLOAT_EQ(s.fraction(), 0);  // not sent (it would be 0.75)
  EXPECT_TRUE(s.step(11.5));
  EXPECT_EQ(s.d("cycleTime"), 11);
  EXPECT_EQ(s.d("time"), 11.5);
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  // A one-cycle run that begins at the load and ends before the first tick still ends with
  // fraction 1 there.
  Sensor t("cycleInterval 0.1");
  t.step(0);
  EXPECT_TRUE(t.active());
  t.step(0.5);
  EXPECT_FALSE(t.active());
  EXPECT_FLOAT_EQ(t.fraction(), 1);
  EXPECT_EQ(t.d("time"), 0.5);
}

TEST(TimeSensor, AOneCycleSensorWhoseCycleIsPastAtLoadStaysInactive) {
  Sensor s("cycleInterval 1");  // startTime 0, loop FALSE: its one cycle was [0, 1)
  EXPECT_FALSE(s.step(10));
  EXPECT_FALSE(s.active());
  EXPECT_EQ(s.d("time"), 0);  // nothing was sent
}

TEST(TimeSensor, StartsAtStartTimeAndEndsAfterOneCycleWithFractionOne) {
  Sensor s("startTime 5 cycleInterval 2");
  EXPECT_FALSE(s.step(4.9));
  EXPECT_TRUE(s.step(5.5));
  EXPECT_TRUE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  EXPECT_EQ(s.d("cycleTime"), 5);
  EXPECT_TRUE(s.step(7.25));  // past the end: the last events, then inactive
  EXPECT_FALSE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 1);
  EXPECT_EQ(s.d("time"), 7.25);
  EXPECT_FALSE(s.step(8));
}

TEST(TimeSensor, StopTimeEndsItWhenAfterStartTime) {
  Sensor s("loop TRUE startTime 1 stopTime 2.5");
  s.step(1);
  EXPECT_TRUE(s.active());
  s.step(2);
  EXPECT_TRUE(s.active());
  s.step(3);
  EXPECT_FALSE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.5f);  // the fraction at stopTime
  // A stopTime at or before startTime is ignored: it loops on.
  Sensor t("loop TRUE startTime 1 stopTime 1");
  t.step(50);  // the load
  t.step(50.25);
  EXPECT_TRUE(t.active());
  EXPECT_FLOAT_EQ(t.fraction(), 0.25f);
}

TEST(TimeSensor, SetStartTimeIsIgnoredWhileActiveAndStartsItWhenNot) {
  Sensor s("startTime 0 cycleInterval 1");
  s.step(10);
  EXPECT_FALSE(s.active());
  // An event at startTime = now (what a TouchSensor's touchTime gives) starts it at this tick.
  ASSERT_TRUE(s.rt->post(s.ts, "set_startTime", vrml::Value(10.0)));
  s.step(10);
  EXPECT_TRUE(s.active());
  EXPECT_EQ(s.d("startTime"), 10);
  ASSERT_TRUE(s.rt->post(s.ts, "set_startTime", vrml::Value(10.5)));  // active: ignored
  s.step(10.4);
  EXPECT_EQ(s.d("startTime"), 10);
  EXPECT_FLOAT_EQ(s.fraction(), 0.4f);
  ASSERT_TRUE(s.rt->post(s.ts, "set_cycleInterval", vrml::Value(5.0)));  // active: ignored
  s.step(10.6);
  EXPECT_EQ(s.d("cycleInterval"), 1);
  s.step(11.2);
  EXPECT_FALSE(s.active());
}

TEST(TimeSensor, SetStopTimeBeforeStartTimeIsIgnoredWhileActive) {
  Sensor s("loop TRUE startTime 2");
  s.step(3);
  ASSERT_TRUE(s.rt->post(s.ts, "set_stopTime", vrml::Value(1.0)));
  s.step(3.5);
  EXPECT_EQ(s.d("stopTime"), 0);
  EXPECT_TRUE(s.active());
  ASSERT_TRUE(s.rt->post(s.ts, "set_stopTime", vrml::Value(4.0)));
  s.step(3.6);
  EXPECT_EQ(s.d("stopTime"), 4);
  s.step(4.1);
  EXPECT_FALSE(s.active());
}

TEST(TimeSensor, SetLoopFalseFinishesTheCurrentCycle) {
  Sensor s("loop TRUE cycleInterval 1");
  s.step(0);
  s.step(3.5);  // in the fourth cycle [3, 4)
  ASSERT_TRUE(s.rt->post(s.ts, "set_loop", vrml::Value(false)));
  s.step(3.8);
  EXPECT_TRUE(s.active());
  s.step(4.2);
  EXPECT_FALSE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 1);
}

TEST(TimeSensor, DisabledWhileRunningSendsItsOutputsThenStops) {
  Sensor s("loop TRUE cycleInterval 4");
  s.step(0);
  s.step(1);
  ASSERT_TRUE(s.rt->post(s.ts, "set_enabled", vrml::Value(false)));
  s.step(2);
  EXPECT_FALSE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.5f);
  EXPECT_EQ(s.d("time"), 2);
  EXPECT_FALSE(s.step(3));  // disabled: nothing
  Sensor off("loop TRUE enabled FALSE");
  EXPECT_FALSE(off.step(1));
}

TEST(TimeSensor, AStopTimePastAtLoadKeepsALoopingSensorInactive) {
  // Clause 4.6.9: a node that would have become inactive before the world was read sends
  // nothing at load.
  Sensor s("loop TRUE startTime 1 stopTime 5");
  EXPECT_FALSE(s.step(10));
  EXPECT_FALSE(s.active());
  EXPECT_EQ(s.d("time"), 0);
  // Read inside [startTime, stopTime): active at once, in the cycle it is in.
  Sensor t("loop TRUE startTime 1 stopTime 50 cycleInterval 2");
  EXPECT_TRUE(t.step(10.5));
  EXPECT_TRUE(t.active());
  EXPECT_EQ(t.d("cycleTime"), 9);
  t.step(10.75);  // its time events from the first tick after the load
  EXPECT_FLOAT_EQ(t.fraction(), 0.875f);
}

TEST(TimeSensor, WithoutLoopAStopTimeInsideTheCycleEndsItThere) {
  Sensor s("startTime 1 stopTime 2.5 cycleInterval 4");
  s.step(0);  // the load
  s.step(2);
  EXPECT_TRUE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  s.step(3);
  EXPECT_FALSE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.375f);  // at stopTime, not at the cycle's end
}

TEST(TimeSensor, SetLoopTrueBeforeTheCycleEndsKeepsItRunning) {
  // Clause 4.6.9: the end of a cycle after set_loop FALSE is overridden by a later set_loop TRUE.
  Sensor s("loop TRUE cycleInterval 1");
  s.step(0);
  s.step(0.5);
  ASSERT_TRUE(s.rt->post(s.ts, "set_loop", vrml::Value(false)));
  s.step(0.6);
  ASSERT_TRUE(s.rt->post(s.ts, "set_loop", vrml::Value(true)));
  s.step(0.7);
  s.step(1.5);
  EXPECT_TRUE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.5f);
  EXPECT_EQ(s.d("cycleTime"), 1);
}

TEST(TimeSensor, ASetStopTimeNotAfterNowEndsItAtOnce) {
  // Clause 4.6.9: startTime < stopTime <= now, sent to an active node: the final events as if
  // stopTime had just been reached, isActive FALSE, and stopTime_changed with the value sent.
  Sensor s("loop TRUE cycleInterval 4");
  s.step(0);
  s.step(2);
  ASSERT_TRUE(s.rt->post(s.ts, "set_stopTime", vrml::Value(1.0)));
  s.step(2);  // the same time: the event alone ends it
  EXPECT_FALSE(s.active());
  EXPECT_EQ(s.d("stopTime"), 1);
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  EXPECT_FALSE(s.step(3));
}

TEST(TimeSensor, StopThenStartInOneTimestampRestartsIt) {
  // Clause 4.6.9's restart: set_stopTime now, then set_startTime now, in one timestamp.
  Sensor s("loop TRUE cycleInterval 4");
  s.step(0);
  s.step(3);
  EXPECT_FLOAT_EQ(s.fraction(), 0.75f);
  ASSERT_TRUE(s.rt->post(s.ts, "set_stopTime", vrml::Value(3.0)));
  ASSERT_TRUE(s.rt->post(s.ts, "set_startTime", vrml::Value(3.0)));
  s.step(3);
  EXPECT_TRUE(s.active());
  EXPECT_EQ(s.d("startTime"), 3);
  EXPECT_EQ(s.d("cycleTime"), 3);
  EXPECT_FLOAT_EQ(s.fraction(), 0);
  s.step(4);
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  // Started again for later: this run ends now, the next begins at its startTime.
  ASSERT_TRUE(s.rt->post(s.ts, "set_stopTime", vrml::Value(4.0)));
  ASSERT_TRUE(s.rt->post(s.ts, "set_startTime", vrml::Value(6.0)));
  s.step(4);
  EXPECT_FALSE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.25f);
  EXPECT_FALSE(s.step(5));
  EXPECT_TRUE(s.step(6.5));
  EXPECT_TRUE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.125f);
}

TEST(TimeSensor, ItsExposedFieldsTakeEventsWhileDisabled) {
  // Clause 6.50: set_ events are processed and their _changed sent whatever enabled says.
  Sensor s("enabled FALSE cycleInterval 1");
  s.step(0);
  ASSERT_TRUE(s.rt->post(s.ts, "set_startTime", vrml::Value(2.0)));
  ASSERT_TRUE(s.rt->post(s.ts, "set_cycleInterval", vrml::Value(3.0)));
  s.step(1);
  EXPECT_EQ(s.d("startTime"), 2);
  EXPECT_EQ(s.d("cycleInterval"), 3);
  EXPECT_FALSE(s.step(2.5));
  // Enabled again inside its cycle: it runs.
  ASSERT_TRUE(s.rt->post(s.ts, "set_enabled", vrml::Value(true)));
  s.step(3.5);
  EXPECT_TRUE(s.active());
  EXPECT_FLOAT_EQ(s.fraction(), 0.5f);
}

TEST(TimeSensor, ANonPositiveCycleIntervalNeverRuns) {
  Sensor s("loop TRUE cycleInterval 0");
  EXPECT_FALSE(s.step(1));
  Sensor t("loop TRUE cycleInterval -1");
  EXPECT_FALSE(t.step(1));
}

TEST(TimeSensor, HeadlessFramesAreDeterministic) {
  // Frame N of a 30 fps run is time N / 30: two runs give the same fractions.
  Sensor a("loop TRUE cycleInterval 1.3"), b("loop TRUE cycleInterval 1.3");
  for (int frame = 0; frame < 90; ++frame) {
    a.step(frame / 30.0);
    b.step(frame / 30.0);
    ASSERT_EQ(a.fraction(), b.fraction()) << frame;
  }
}

}  // namespace
}  // namespace hanim::runtime
