/* Example user controller in C: the PD law u = -kp * position - kd * rate, the same law as the
 * built-in "pd" model, so a test can compare the two bit for bit.
 *
 * Channels: sensor 0 is the position (m), sensor 1 the rate (m/s); actuator 0 the force (N).
 * Config string: "kp=<N/m> kd=<N s/m>", whitespace separated, both optional (default 0). */
#include "adapters/control/swashplate_controller.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  double kp; /* N/m */
  double kd; /* N s/m */
} PdState;

int swashplate_controller_abi_version(void) { return SWASHPLATE_CONTROLLER_ABI_VERSION; }

/* Parses "key=value" words; anything else is an error, so a typo in the case is not ignored. */
static int parseConfig(const char* config, PdState* s, char* error, int error_size) {
  const char* p = config;
  while (*p) {
    while (*p == ' ' || *p == '\t' || *p == '\n') ++p;
    if (!*p) break;
    double* target = NULL;
    if (strncmp(p, "kp=", 3) == 0) target = &s->kp;
    if (strncmp(p, "kd=", 3) == 0) target = &s->kd;
    char* end = NULL;
    if (target) *target = strtod(p + 3, &end);
    if (!target || end == p + 3 || (*end && *end != ' ' && *end != '\t' && *end != '\n')) {
      snprintf(error, (size_t)error_size, "pd example: bad config word at '%s' (expected kp=<value> kd=<value>)", p);
      return 1;
    }
    p = end;
  }
  return 0;
}

void* swashplate_controller_init(const char* const* sensor_names, int n_sensors, const char* const* actuator_names,
                                 int n_actuators, const char* config, char* error, int error_size) {
  (void)sensor_names;
  (void)actuator_names;
  if (n_sensors != 2 || n_actuators != 1) {
    snprintf(error, (size_t)error_size, "pd example: needs 2 sensors (position, rate) and 1 actuator, got %d and %d",
             n_sensors, n_actuators);
    return NULL;
  }
  PdState* s = (PdState*)calloc(1, sizeof(PdState));
  if (!s) {
    snprintf(error, (size_t)error_size, "pd example: out of memory");
    return NULL;
  }
  if (parseConfig(config, s, error, error_size)) {
    free(s);
    return NULL;
  }
  return s;
}

int swashplate_controller_step(void* state, double time, const double* sensors, double* actuators, char* error,
                               int error_size) {
  (void)time;
  (void)error;
  (void)error_size;
  const PdState* s = (const PdState*)state;
  /* Same expression and order as the built-in model, so the results are identical bit for bit. */
  actuators[0] = -s->kp * sensors[0] - s->kd * sensors[1];
  return 0;
}

/* The PD law has no dynamic state; the gains are the whole state, which makes save/restore trivial. */
long swashplate_controller_save(void* state, void* buffer, long size) {
  if (!buffer) return (long)sizeof(PdState);
  if (size < (long)sizeof(PdState)) return -1;
  memcpy(buffer, state, sizeof(PdState));
  return (long)sizeof(PdState);
}

int swashplate_controller_restore(void* state, const void* buffer, long size, char* error, int error_size) {
  if (size != (long)sizeof(PdState)) {
    snprintf(error, (size_t)error_size, "pd example: state of %ld bytes, expected %zu", size, sizeof(PdState));
    return 1;
  }
  memcpy(state, buffer, sizeof(PdState));
  return 0;
}

void swashplate_controller_terminate(void* state) { free(state); }
