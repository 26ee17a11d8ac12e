// The model registry: the kinds a program serves, and the error that names them.
#include <gtest/gtest.h>

#include "aeroact/config/config.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/model/registry.hpp"

namespace aeroact {
namespace {

TEST(ModelRegistry, CreatesARegisteredKindAndNamesTheKindsOnAnUnknownOne) {
  model::ModelRegistry registry;
  int built = 0;
  registry.add("hover", "brake to a hover", [&](const model::ModelSite&) -> std::unique_ptr<model::ActionModel> {
    ++built;
    return std::make_unique<model::HoverModel>(trajectory::ChunkSpec{}, trajectory::YawRule{});
  });
  registry.add("worker", "a worker", [](const model::ModelSite&) -> std::unique_ptr<model::ActionModel> {
    throw model::ModelError("not in this test");
  });
  EXPECT_EQ(registry.kinds(), (std::vector<std::string>{"hover", "worker"}));
  EXPECT_NE(registry.help().find("hover"), std::string::npos);
  EXPECT_THROW(registry.add("hover", "again", {}), std::logic_error);

  const auto cfg = config::Config::defaults();
  const model::ModelSite site{cfg, nullptr, {{0, "drone0"}}};
  auto m = registry.create("hover", site);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(built, 1);
  EXPECT_EQ(m->info().id.rfind("hover", 0), 0u) << m->info().id;
  try {
    registry.create("expert", site);
    FAIL() << "created a kind nobody registered";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'expert'"), std::string::npos) << what;
    EXPECT_NE(what.find("hover | worker"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace aeroact
