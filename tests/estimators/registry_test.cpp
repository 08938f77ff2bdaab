// The estimator registry: its table is well formed, and each estimator's parameter table
// (what --help, --list and docs/ show) is exactly the keys its factory reads.

#include "estimators/registry.h"

#include "sim/error.h"
#include "sim/params.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

namespace depthsim::estimators {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// A value of `spec`'s type that its factory can read (it may refuse it as out of range,
// but not as an unknown key): `n` varies the numbers so that required bounds can order.
nlohmann::json sample(const ParamSpec& spec, int n) {
    switch (spec.type) {
        case ParamType::kNumber:
            return 1.0 + n;
        case ParamType::kInteger:
            return 3 + 2 * n;
        case ParamType::kBoolean:
            return spec.default_text != "true";
        case ParamType::kString:
            return spec.choices.empty() ? std::string("raw") : std::string(spec.choices.back());
        case ParamType::kSize:
            return {9, 7};
        case ParamType::kVec3List:
            return {{0.0, 0.0, 1.0}};
    }
    return nullptr;
}

// The block with every required key of `info` set.
nlohmann::json required_block(const EstimatorInfo& info) {
    nlohmann::json block = nlohmann::json::object();
    int n = 0;
    for (const ParamSpec& p : info.params) {
        if (p.required) block[std::string(p.key)] = sample(p, n++);
    }
    return block;
}

bool in_table(const EstimatorInfo& info, const std::string& key) {
    for (const ParamSpec& p : info.params) {
        if (p.key == key) return true;
    }
    return false;
}

TEST(EstimatorRegistry, BuiltInTableNamesEveryEstimatorOnce) {
    const EstimatorRegistry& r = builtin_estimators();
    EXPECT_EQ(estimator_names(r),
              "bm, sgm, asw, plane_sweep, structured_light, tof_cw, tof_pulsed");
    ASSERT_NE(r.find_family("stereo"), nullptr);
    ASSERT_NE(r.find_family("tof"), nullptr);
    EXPECT_EQ(r.find("nosuch"), nullptr);
    EXPECT_EQ(r.member_for_sensor(*r.find_family("tof"), "tof_pulsed")->name, "tof_pulsed");
    EXPECT_EQ(r.member_for_sensor(*r.find_family("tof"), "camera"), nullptr);
    const sim::Params method = sim::Params::root({{"method", "asw"}}, "suite.json");
    EXPECT_EQ(r.member_by_selector(*r.find_family("stereo"), method).name, "asw");
    const sim::Params none = sim::Params::root(nlohmann::json::object(), "suite.json");
    EXPECT_EQ(r.member_by_selector(*r.find_family("stereo"), none).name, "sgm");
    const sim::Params bad = sim::Params::root({{"method", "census"}}, "suite.json");
    EXPECT_THROW(r.member_by_selector(*r.find_family("stereo"), bad), sim::ConfigError);
}

TEST(EstimatorRegistry, RefusesATableWithANameTwiceOrAnUnknownMember) {
    const EstimatorInfo* sgm = builtin_estimators().find("sgm");
    EXPECT_THROW(EstimatorRegistry({sgm, sgm}, {}), sim::InternalError);
    EXPECT_THROW(EstimatorRegistry({sgm}, {{"f", "", {"nosuch"}, "method", "nosuch", ""}}),
                 sim::InternalError);
    EXPECT_THROW(builtin_estimators().with(*sgm), sim::InternalError);
}

TEST(EstimatorRegistry, ParameterTablesAreTheKeysTheFactoriesRead) {
    for (const EstimatorInfo* info : builtin_estimators().estimators()) {
        // Every key the factory reads (defaults included) is in the table.
        const sim::Params root = sim::Params::root(required_block(*info), "test.json");
        const auto estimator = info->make(root);
        root.finish();
        const nlohmann::json resolved = root.resolved();
        for (const auto& [key, value] : resolved.items()) {
            EXPECT_TRUE(in_table(*info, key)) << info->name << " reads " << key;
        }
        // Every key of the table is read: a block that sets it is not refused as unknown.
        int n = 10;
        for (const ParamSpec& p : info->params) {
            nlohmann::json block = required_block(*info);
            block[std::string(p.key)] = sample(p, n++);
            const sim::Params with = sim::Params::root(block, "test.json");
            try {
                info->make(with);
                with.finish();
            } catch (const sim::ConfigError& e) {
                EXPECT_THAT(e.what(), Not(HasSubstr("unknown key"))) << info->name;
            }
        }
        // And an unknown key is refused.
        nlohmann::json block = required_block(*info);
        block["no_such_key"] = 1;
        const sim::Params unknown = sim::Params::root(block, "test.json");
        try {
            info->make(unknown);
            unknown.finish();
            ADD_FAILURE() << info->name << " took an unknown key";
        } catch (const sim::ConfigError& e) {
            EXPECT_THAT(e.what(), HasSubstr("/no_such_key: unknown key")) << info->name;
        }
    }
}

TEST(EstimatorRegistry, FlagsAreTheKeysWithDashesUnlessNamed) {
    EXPECT_EQ(flag_of({"max_disp", ParamType::kInteger, "", ""}), "--max-disp");
    EXPECT_EQ(flag_of({"lr_check", ParamType::kBoolean, "", "", "--no-lr-check", true}),
              "--no-lr-check");
    std::set<std::string> flags;
    for (const EstimatorInfo* info : builtin_estimators().estimators()) {
        flags.clear();
        for (const ParamSpec& p : info->params) {
            EXPECT_TRUE(flags.insert(flag_of(p)).second) << info->name << " " << flag_of(p);
        }
    }
}

}  // namespace
}  // namespace depthsim::estimators
