/* LinearGain computing its output only in its step, with FMU state (LinearGain/model.c,
 * STEP_GAIN). */
#define STEP_GAIN
#include "../LinearGain/model.c"
