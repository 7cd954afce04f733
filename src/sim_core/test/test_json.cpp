// The JSON layer (sim_core/json.h): member order, round-trip numbers, null for non-finite values,
// escaping, roots.
#include "sim_core/json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

namespace sim_core {
namespace json {
namespace {

TEST(Json, MembersKeepTheirOrder) {
  Json j{{"zeta", 1}, {"alpha", 2}};
  j["mid"] = 3;
  EXPECT_EQ(text(j), "{\"zeta\":1,\"alpha\":2,\"mid\":3}");
}

TEST(Json, NumbersReadBackExactly) {
  // 0.1 + 0.2 and 1/3 need 17 significant digits; the text must read back to the same double
  // (strtod, independent of the writer).
  for (double v : {0.1 + 0.2, 1.0 / 3.0, -6.182e-300, 1e308, 5e-324, -0.0, 86400.0}) {
    const std::string t = text(number(v));
    EXPECT_EQ(std::strtod(t.c_str(), nullptr), v) << t;
    EXPECT_EQ(parse(t).get<double>(), v) << t;
  }
}

TEST(Json, NonFiniteAndAbsentNumbersAreNull) {
  EXPECT_TRUE(number(std::nan("")).is_null());
  EXPECT_TRUE(number(std::numeric_limits<double>::infinity()).is_null());
  EXPECT_TRUE(number(std::optional<double>()).is_null());
  EXPECT_EQ(number(std::optional<double>(2.5)).get<double>(), 2.5);
  EXPECT_EQ(text(Json{{"tau", number(-std::numeric_limits<double>::infinity())}}),
            "{\"tau\":null}");
}

TEST(Json, StringsAreEscaped) {
  const Json j{{"out", "a \"b\"\\c\n"}};
  EXPECT_EQ(text(j), "{\"out\":\"a \\\"b\\\"\\\\c\\n\"}");
  EXPECT_EQ(parse(text(j))["out"], "a \"b\"\\c\n");
}

TEST(Json, RootsAreReImPairs) {
  const Json r = roots({{-1.5, 2.0}, {0.25, -0.0}});
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0]["re"].get<double>(), -1.5);
  EXPECT_EQ(r[0]["im"].get<double>(), 2.0);
  EXPECT_EQ(r[1]["re"].get<double>(), 0.25);
  EXPECT_EQ(text(roots({})), "[]");
}

TEST(Json, ParseNamesWhatIsNotJson) {
  try {
    parse("{\"a\": ", "the sidecar x.meta.json");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the sidecar x.meta.json is not valid JSON"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace json
}  // namespace sim_core
