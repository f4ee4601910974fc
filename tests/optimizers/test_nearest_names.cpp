// The "did you mean" helper: the optimal-string-alignment distance on known pairs, and which allowed
// names it offers (at most 2 edits and fewer than the name's length, or a prefix of 3 characters).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "optimizers/nearest_names.hpp"

using beamride::opt::did_you_mean;
using beamride::opt::edit_distance;
using beamride::opt::nearest_names;

TEST(NearestNames, DistanceCountsATranspositionAsOneEdit) {
  EXPECT_EQ(edit_distance("flight", "flight"), 0);
  EXPECT_EQ(edit_distance("fligth", "flight"), 1);  // adjacent transposition (Levenshtein: 2)
  EXPECT_EQ(edit_distance("flight", "flights"), 1);
  EXPECT_EQ(edit_distance("fight", "flight"), 1);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3);
  EXPECT_EQ(edit_distance("", "abc"), 3);
  EXPECT_EQ(edit_distance("ca", "abc"), 3);   // optimal string alignment: no edit of a transposed pair
  EXPECT_EQ(edit_distance("RUN", "run"), 0);  // case is ignored
}

TEST(NearestNames, OffersTheNearestAllowedNames) {
  const std::vector<std::string> kinds = {"aero", "flight", "optics", "single_pulse", "scaling_theory"};
  EXPECT_EQ(did_you_mean("fligth", kinds), " (did you mean \"flight\"?)");
  EXPECT_EQ(nearest_names("single", kinds), std::vector<std::string>{"single_pulse"});  // a prefix
  EXPECT_EQ(nearest_names("zzz", kinds), std::vector<std::string>{});
  EXPECT_EQ(nearest_names("flight", kinds), std::vector<std::string>{});  // itself is no suggestion
  // two edits from "ga" are anything of two letters: a name needs more characters than edits
  EXPECT_EQ(nearest_names("x", {"ga", "nlopt"}), std::vector<std::string>{});
  EXPECT_EQ(nearest_names("gq", {"ga", "nlopt"}), std::vector<std::string>{"ga"});
  // nearest first, at most three, ties in the given order
  EXPECT_EQ(nearest_names("rays", {"ray", "max_point", "rayz", "days", "bays"}),
            (std::vector<std::string>{"ray", "rayz", "days"}));
  EXPECT_EQ(did_you_mean("rya", {"ray", "rye"}), " (did you mean \"ray\" or \"rye\"?)");
  EXPECT_EQ(did_you_mean(std::string(5000, 'a'), {std::string(4999, 'a')}),
            "");  // no quadratic work on huge input
}
