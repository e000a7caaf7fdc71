// Shared gtest main: GSL must report errors by return code, never abort(), as in liquefy's main.
#include <gsl/gsl_errno.h>
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  gsl_set_error_handler_off();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
