#include "tests/default_model_for_tests.h"

#include <filesystem>
#include <memory>

#include "body/default_model.h"
#include "tests/test_support.h"

namespace d3p::test {

const BodyModel* DefaultBodyModelForTests() {
  static const std::unique_ptr<BodyModel> model = []() -> std::unique_ptr<BodyModel> {
    if (std::filesystem::exists(D3P_BUILT_DEFAULT_MODEL)) return std::make_unique<BodyModel>(ReadBodyModel(D3P_BUILT_DEFAULT_MODEL));
    const auto data = DataDir();
    if (!data || !std::filesystem::exists(*data / "makehuman") || !std::filesystem::exists(*data / "ansur2")) return nullptr;
    DefaultModelOptions options;
    options.data_dir = *data;
    return std::make_unique<BodyModel>(BuildDefaultBodyModel(options));
  }();
  return model.get();
}

}  // namespace d3p::test
