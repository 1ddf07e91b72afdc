#include "tests/default_model_for_tests.h"

#include <filesystem>
#include <memory>

#include "body/body_model_file.h"
#include "body/model_location.h"
#include "tests/test_support.h"

namespace d3p::test {

const BodyModel* DefaultBodyModelForTests() {
  // The model the build made (rebuilding it takes model_build/ and the
  // centring's shape fit, which these tests leave to the build and to
  // tests/model_build/); absent without the shared data.
  static const std::unique_ptr<BodyModel> model = []() -> std::unique_ptr<BodyModel> {
    if (!std::filesystem::exists(D3P_BUILT_DEFAULT_MODEL)) return nullptr;
    return std::make_unique<BodyModel>(ReadBodyModel(D3P_BUILT_DEFAULT_MODEL));
  }();
  return model.get();
}

}  // namespace d3p::test
