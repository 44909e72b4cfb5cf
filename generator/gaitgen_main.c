/* gaitgen — the stand-alone generator the build uses to (re)generate
 * generated/<name>.{h,c}; the same pipeline as `gait generate`. */
#include "gen_driver.h"

int main(int argc, char **argv) { return gen_driver_main(argc, argv, "gaitgen"); }
