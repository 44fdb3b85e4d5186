/* Deliberately broken controllers for the tests, one library per variant (compile definitions):
 *   SWASHPLATE_BROKEN_WRONG_ABI     reports ABI version 99;
 *   SWASHPLATE_BROKEN_MISSING_STEP  exports no swashplate_controller_step;
 *   SWASHPLATE_BROKEN_NAN           writes NaN to every actuator.
 * Not in the header's prototypes on purpose where a symbol is missing or wrong. */
#include "adapters/control/swashplate_controller.h"

#include <math.h>
#include <stdlib.h>

int swashplate_controller_abi_version(void) {
#ifdef SWASHPLATE_BROKEN_WRONG_ABI
  return 99;
#else
  return SWASHPLATE_CONTROLLER_ABI_VERSION;
#endif
}

void* swashplate_controller_init(const char* const* sensor_names, int n_sensors, const char* const* actuator_names,
                                 int n_actuators, const char* config, char* error, int error_size) {
  (void)sensor_names;
  (void)n_sensors;
  (void)actuator_names;
  (void)n_actuators;
  (void)config;
  (void)error;
  (void)error_size;
  return malloc(1); /* any non-NULL state */
}

#ifndef SWASHPLATE_BROKEN_MISSING_STEP
int swashplate_controller_step(void* state, double time, const double* sensors, double* actuators, char* error,
                               int error_size) {
  (void)state;
  (void)time;
  (void)sensors;
  (void)error;
  (void)error_size;
#ifdef SWASHPLATE_BROKEN_NAN
  actuators[0] = NAN;
#else
  actuators[0] = 0.0;
#endif
  return 0;
}
#endif

void swashplate_controller_terminate(void* state) { free(state); }
