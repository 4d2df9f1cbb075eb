// The one "did you mean" hint of the unknown-name messages.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../src/did_you_mean.hpp"

using blowout::detail::did_you_mean;

TEST(DidYouMean, SuggestsTheClosestCandidateTheFirstOfEquals) {
  const std::vector<std::string> c = {"base", "name", "description", "bass"};
  EXPECT_EQ(did_you_mean("bsae", c), "; did you mean 'base'?");
  EXPECT_EQ(did_you_mean("basx", c), "; did you mean 'base'?");  // base and bass: 1 edit
  EXPECT_EQ(did_you_mean("descripton", c), "; did you mean 'description'?");
}

TEST(DidYouMean, NothingWhenNoCandidateIsALikelyTypo) {
  const std::vector<std::string> c = {"base", "name"};
  EXPECT_EQ(did_you_mean("grid", c), "");
  EXPECT_EQ(did_you_mean("x", {}), "");
  // Longer words allow more edits: a third of their length.
  EXPECT_EQ(did_you_mean("vehicle.mas_kilo", std::vector<std::string>{"vehicle.mass_kg"}),
            "; did you mean 'vehicle.mass_kg'?");
}
