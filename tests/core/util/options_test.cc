// Options machinery (core/util/options.h, core/util/options_json.h): every field listed once gives
// the JSON stored with a run and reads it back; the member count catches a field left out; bad
// values fail with one line naming the option.
#include "core/util/options.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <limits>

#include "core/record/rig.h"
#include "core/util/options_json.h"

namespace tubescope {
namespace {

struct Inner {
  int a = 1;
  double b = 2.5;
  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("a", s.a);
    v("b", s.b);
  }
  void Check() const { options::ExpectInRange("a", a, 0, 10); }
};

enum class Colour { kRed, kBlue };
constexpr std::array<NamedValue<Colour>, 2> Names(Colour) {
  return {{{Colour::kRed, "red"}, {Colour::kBlue, "blue"}}};
}

struct Outer {
  Inner inner;
  std::string name = "x";
  bool flag = false;
  std::size_t count = 3;
  std::optional<int> first;
  std::vector<double> heights{150., 450.};
  Eigen::Vector3d up{0., -1., 0.};
  Colour colour = Colour::kRed;
  std::vector<Inner> list;  // e.g. one per camera
  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("inner", s.inner);
    v("name", s.name);
    v("flag", s.flag);
    v("count", s.count);
    v("first", s.first);
    v("heights", s.heights);
    v("up", s.up);
    v("colour", s.colour);
    v("list", s.list);
  }
  void Check() const { options::CheckWithin("inner", inner); }
};

struct Forgetful {  // lists one field fewer than it has
  int a = 0, b = 0;
  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("a", s.a);
  }
};

TEST(Options, MemberCountSeesEveryKindOfMember) {
  EXPECT_EQ(options::MemberCount<Inner>(), 2u);
  EXPECT_EQ(options::MemberCount<Outer>(), 9u);
  EXPECT_TRUE(options::ListsEveryField<Outer>());
  EXPECT_FALSE(options::ListsEveryField<Forgetful>());
  EXPECT_TRUE(options::ListsEveryField<Board>());
}

TEST(Options, JsonRoundTripKeepsEveryValue) {
  Outer o;
  o.inner.a = 7;
  o.inner.b = 0.1 + 0.2;  // not a short decimal: must survive exactly
  o.name = "pair \"B\"";
  o.flag = true;
  o.count = 12;
  o.first = 4;
  o.heights = {1., 2., 3.};
  o.up = {0.25, -0.5, 1e-17};
  o.colour = Colour::kBlue;
  o.list = {Inner{3, 0.5}, Inner{4, -1.}};
  const std::string json = options::ToJson(o);
  EXPECT_NE(json.find(R"("colour":"blue")"), std::string::npos) << json;
  const Outer back = options::FromJson<Outer>(json);
  EXPECT_EQ(back.inner.a, 7);
  EXPECT_EQ(back.inner.b, 0.1 + 0.2);
  EXPECT_EQ(back.name, o.name);
  EXPECT_TRUE(back.flag);
  EXPECT_EQ(back.count, 12u);
  EXPECT_EQ(back.first, 4);
  EXPECT_EQ(back.heights, o.heights);
  EXPECT_EQ(back.up, o.up);
  EXPECT_EQ(back.colour, Colour::kBlue);
  ASSERT_EQ(back.list.size(), 2u);
  EXPECT_EQ(back.list[1].a, 4);
  EXPECT_EQ(back.list[1].b, -1.);
  EXPECT_EQ(options::ToJson(back), json);
  // Missing keys keep their defaults; null resets an optional.
  const Outer partial = options::FromJson<Outer>(R"({"inner": {"b": 9}, "first": null})");
  EXPECT_EQ(partial.inner.a, 1);
  EXPECT_EQ(partial.inner.b, 9.);
  EXPECT_FALSE(partial.first.has_value());
}

TEST(Options, StoredJsonWithUnknownKeysOrWrongTypesNamesTheKey) {
  try {
    options::FromJson<Outer>(R"({"inner": {"c": 1}})");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "inner.c") << e.what();
  }
  try {
    options::FromJson<Outer>(R"({"flag": 1})");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "flag") << e.what();
    EXPECT_NE(std::string(e.what()).find("true or false"), std::string::npos) << e.what();
  }
  EXPECT_THROW(options::FromJson<Outer>(R"({"up": [1, 2]})"), OptionError);
  try {
    options::FromJson<Outer>(R"({"list": [{"a": 1}, {"c": 2}]})");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "list[1].c") << e.what();
  }
  try {
    options::FromJson<Outer>(R"({"colour": "green"})");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()), "option colour = 'green': expected red or blue");
  }
  EXPECT_THROW(options::FromJson<Outer>("{not json"), Error);
}

TEST(Options, CheckNamesTheNestedOptionAndTheValue) {
  Outer o;
  o.inner.a = 11;
  try {
    o.Check();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "inner.a");
    EXPECT_EQ(std::string(e.what()), "option inner.a = 11: expected a number from 0 to 10");
  }
  EXPECT_THROW(options::ExpectPositive("x", 0.), OptionError);
  EXPECT_THROW(options::ExpectPositive("x", std::numeric_limits<double>::infinity()), OptionError);
  EXPECT_THROW(options::ExpectNonNegative("x", std::nan("")), OptionError);
  EXPECT_NO_THROW(options::ExpectNonNegative("x", 0));
}

}  // namespace
}  // namespace tubescope
