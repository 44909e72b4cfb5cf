/* gaitgen — the stand-alone generator the build uses to (re)generate
 * generated/<name>.{h,c}; the same pipeline as `gait generate`. */
#include <signal.h>

#include "gen_driver.h"
#include "gu_util.h"

int main(int argc, char **argv)
{
  /* a file size limit is a write error the driver reports, not a kill; an
     interrupt removes the temporary files being written (as `gait`) */
  signal(SIGXFSZ, SIG_IGN);
  gu_cleanup_arm("\ngaitgen: interrupted: no output file was left half-written\n");
  return gen_driver_main(argc, argv, "gaitgen");
}
