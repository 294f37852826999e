// Bugs found by the fuzz targets, checked for the exact outcome (the replay tests fuzz.replay.*
// only check that the committed inputs no longer crash, hang or leak).

#include <gtest/gtest.h>

#include <string>

#include "slithers/core/model/urdf.hpp"

namespace slithers::model {
namespace {

// regressions/urdf/self_loop_*: urdfdom accepts a joint from a link to itself; walking up from
// the tip looped for ever, the default-tip search recursed until the stack overflowed, and the
// parsed links leaked (each holds itself).
constexpr const char* kSelfLoop = R"(<robot name="loop">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="self" type="revolute"><parent link="l2"/><child link="l2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l2"/><child link="tip"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>)";

// regressions/urdf/two_link_cycle_beside_tree: two links that are each other's parent, beside
// a valid tree.
constexpr const char* kTwoLinkCycle = R"(<robot name="cycle">
  <link name="x"/><link name="y"/><link name="base"/><link name="arm"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="xy" type="continuous"><parent link="x"/><child link="y"/><axis xyz="0 0 1"/></joint>
  <joint name="yx" type="continuous"><parent link="y"/><child link="x"/><axis xyz="0 0 1"/></joint>
</robot>)";

UrdfImportOptions chain(const std::string& base, const std::string& tip) {
  UrdfImportOptions o;
  o.base_link = base;
  o.tip_link = tip;
  return o;
}

void expect_cycle_error(const char* urdf, const UrdfImportOptions& options, const std::string& link) {
  auto r = load_urdf(urdf, options);
  ASSERT_FALSE(r.ok());
  ASSERT_NE(r.error().code, Code::kFailedPrecondition) << r.error().message;  // urdfdom is required
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("link '" + link + "' is its own ancestor"), std::string::npos)
      << r.error().message;
}

TEST(FuzzRegression, UrdfSelfLoopFromTipIsRejected) { expect_cycle_error(kSelfLoop, chain("", "tip"), "l2"); }

TEST(FuzzRegression, UrdfSelfLoopAsBaseIsRejected) { expect_cycle_error(kSelfLoop, chain("l2", ""), "l2"); }

TEST(FuzzRegression, UrdfSelfLoopOffTheChainIsRejected) {
  // The chain base -> l1 itself is fine, but the file is malformed: rejected all the same.
  expect_cycle_error(kSelfLoop, chain("", "l1"), "l2");
}

TEST(FuzzRegression, UrdfTwoLinkCycleIsRejected) {
  auto r = load_urdf(kTwoLinkCycle, chain("", "x"));
  ASSERT_FALSE(r.ok());
  ASSERT_NE(r.error().code, Code::kFailedPrecondition) << r.error().message;  // urdfdom is required
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("is its own ancestor (the joints form a cycle)"), std::string::npos)
      << r.error().message;
}

TEST(FuzzRegression, UrdfCycleInAFileUrdfdomRejectsIsFoundFirst) {
  // regressions/urdf/self_loop_leak_on_rejected_file: urdfdom linked l2 to itself, then failed on
  // the missing link and dropped its half-built model, leaking it. The cycle is now found
  // before urdfdom runs.
  auto r = load_urdf(R"(<robot name="r"><link name="a"/><link name="l2"/>
    <joint name="self" type="revolute"><parent link="l2"/><child link="l2"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <joint name="j" type="revolute"><parent link="l2"/><child link="missing"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)",
                     {});
  ASSERT_FALSE(r.ok());
  ASSERT_NE(r.error().code, Code::kFailedPrecondition) << r.error().message;  // urdfdom is required
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("link 'l2' is its own ancestor"), std::string::npos) << r.error().message;
}

TEST(FuzzRegression, UrdfDeepNestingIsRejectedBeforeParsing) {
  // regressions/urdf/nesting_100k_deep: tinyxml's recursive parser overflowed the stack.
  std::string xml = R"(<robot name="n">)";
  for (int i = 0; i < 100000; ++i) xml += "<a>";
  for (int i = 0; i < 100000; ++i) xml += "</a>";
  xml += "</robot>";
  auto r = load_urdf(xml, {});
  ASSERT_FALSE(r.ok());
  ASSERT_NE(r.error().code, Code::kFailedPrecondition) << r.error().message;  // urdfdom is required
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("nested more than 1000 deep"), std::string::npos) << r.error().message;
}

/// `<robot name="n">` + `open` x n + `close` x n + `</robot>`, after `prolog`.
std::string nested(const std::string& prolog, const std::string& open, const std::string& close, int n) {
  std::string xml = prolog + R"(<robot name="n">)";
  for (int i = 0; i < n; ++i) xml += open;
  for (int i = 0; i < n; ++i) xml += close;
  xml += "</robot>";
  return xml;
}

::testing::AssertionResult rejected_as_too_deep(const std::string& xml) {
  auto r = load_urdf(xml, {});
  if (r.ok()) return ::testing::AssertionFailure() << "accepted";
  if (r.error().code != Code::kInvalidArgument ||
      r.error().message.find("nested more than 1000 deep") == std::string::npos) {
    return ::testing::AssertionFailure() << "code " << static_cast<int>(r.error().code) << ": " << r.error().message;
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult not_too_deep(const std::string& xml) {
  auto r = load_urdf(xml, {});
  if (!r.ok() && r.error().message.find("nested more than") != std::string::npos) {
    return ::testing::AssertionFailure() << r.error().message;
  }
  return ::testing::AssertionSuccess();
}

TEST(FuzzRegression, UrdfNestingWithTagEndsInsideAttributeValuesIsRejected) {
  // Issue 15: `<a x="/>">` 50 000 deep passed the old count (it read the '/>' inside the value as
  // an empty tag) and tinyxml overflowed a gRPC thread's stack. 20 000 survived; these crashed.
  for (const int n : {50000, 100000, 200000}) {
    EXPECT_TRUE(rejected_as_too_deep(nested("", R"(<a x="/>">)", "</a>", n))) << n << " levels";
    EXPECT_TRUE(rejected_as_too_deep(nested("", "<a x='/>'>", "</a>", n))) << n << " levels, single quotes";
  }
  // End tags inside values close nothing.
  EXPECT_TRUE(rejected_as_too_deep(nested("", R"(<a x="</a>">)", "</a>", 1001)));
  EXPECT_TRUE(rejected_as_too_deep(nested("", "<a x = \n'</a></a>' y=\"/>\">", "</a>", 1001)));
}

TEST(FuzzRegression, UrdfNestingCountsWhatTinyxmlParses) {
  // Markup in comments and CDATA is text: 999 levels stay within the bound.
  EXPECT_TRUE(not_too_deep(nested("", "<a><!-- <b><b><b> --><![CDATA[<c><c>]]>", "</a>", 999)));
  // tinyxml ends <!DOCTYPE ...> and <?pi ...> at the first '>', also inside an internal subset or
  // a quoted entity value: what follows is parsed as elements, so it is counted.
  EXPECT_TRUE(rejected_as_too_deep(nested(R"(<!DOCTYPE robot [ <!ENTITY e "x>)", "<a>", "</a>", 1001)));
  EXPECT_TRUE(rejected_as_too_deep(nested(R"(<?pi x="a>)", "<a>", "</a>", 1001)));
  // The declaration's quoted values may hold '>'.
  EXPECT_TRUE(not_too_deep(nested(R"(<?xml version="1.0>" encoding="ISO-8859-1"?>)", "<a>", "</a>", 999)));
  EXPECT_TRUE(rejected_as_too_deep(nested(R"(<?xml version="1.0>"?>)", "<a>", "</a>", 1001)));
  // In UTF-8 mode (declaration with encoding UTF-8, or none) a lead byte takes the next bytes with
  // it: here the closing quote, so that '/>' is inside the value and '>' opens the element.
  const std::string hidden = "<a x=\"\xC3\"/>\">";
  EXPECT_TRUE(rejected_as_too_deep(nested(R"(<?xml version="1.0" encoding="UTF-8"?>)", hidden, "</a>", 1001)));
  EXPECT_TRUE(rejected_as_too_deep(nested("\xEF\xBB\xBF", hidden, "</a>", 1001)));
  // ... and not in legacy mode, where the same bytes are empty elements.
  EXPECT_TRUE(not_too_deep(nested(R"(<?xml version="1.0" encoding="ISO-8859-1"?>)", hidden, "</a>", 1001)));
  // A numeric character reference reaches to the next ';' (tinyxml's GetEntity), across a quote.
  EXPECT_TRUE(rejected_as_too_deep(nested("", "<a x=\"&#x\"/>x1;\">", "</a>", 1001)));
  EXPECT_TRUE(rejected_as_too_deep(nested("", "<a x=\"&#\"/>#1;\">", "</a>", 1001)));
}

TEST(FuzzRegression, UrdfWithANulByteIsRejected) {
  // tinyxml reads a C string, but its GetChar steps over a whole UTF-8 sequence: after a lead byte
  // it would step over the NUL into text the depth scan never saw.
  std::string xml = "<robot name=\"n\"><link name=\"a\"/>\xF0";
  const std::size_t nul = xml.size();
  xml += '\0';
  xml += "<a><a></a></a></robot>";
  auto r = load_urdf(xml, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("NUL byte at offset " + std::to_string(nul)), std::string::npos)
      << r.error().message;
}

TEST(FuzzRegression, UrdfLongChainWithDefaultTipIsAnErrorNotACrash) {
  // regressions/urdf/chain_30k_links_default_tip: the default-tip search recursed once per link.
  constexpr int kLinks = 30000;
  std::string xml = R"(<robot name="deep">)";
  for (int i = 0; i <= kLinks; ++i) xml += "<link name=\"l" + std::to_string(i) + "\"/>";
  for (int i = 0; i < kLinks; ++i) {
    xml += "<joint name=\"j" + std::to_string(i) + "\" type=\"continuous\"><parent link=\"l" + std::to_string(i) +
           "\"/><child link=\"l" + std::to_string(i + 1) + "\"/><axis xyz=\"0 0 1\"/></joint>";
  }
  xml += "</robot>";
  auto r = load_urdf(xml, {});
  ASSERT_FALSE(r.ok());  // 30 000 joints: more variables than a model may have
  ASSERT_NE(r.error().code, Code::kFailedPrecondition) << r.error().message;  // urdfdom is required
  EXPECT_EQ(r.error().code, Code::kInvalidArgument) << r.error().message;
}

TEST(FuzzRegression, UrdfTreeWithoutCycleStillImports) {
  // The cycle check must not reject a plain chain (the toy robot of urdf/toy.urdf, shortened).
  auto r = load_urdf(R"(<robot name="ok"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <joint name="k" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
      <limit lower="0" upper="1" velocity="1" effort="1"/></joint></robot>)",
                     {});
  ASSERT_TRUE(r.ok() || r.error().code != Code::kFailedPrecondition) << r.error().message;  // urdfdom is required
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->num_joints(), 2);
}

}  // namespace
}  // namespace slithers::model
