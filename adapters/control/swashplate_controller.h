/* The C ABI of a user's controller in a shared library (control role, model "library").
 *
 * A library exports these functions with C linkage (in C++: extern "C", which this header
 * provides). The server loads it with dlopen, checks swashplate_controller_abi_version() against
 * SWASHPLATE_CONTROLLER_ABI_VERSION and refuses the library, naming it, when the version differs
 * or a required symbol is missing.
 *
 * Life cycle, all calls from one thread of the server process:
 *   abi_version -> init (once) -> step (once at t = 0, then once per coupling step)
 *               -> [save | restore at step boundaries] -> terminate (once, also after a failure).
 *
 * Units: time in s; sensor and actuator values in the units of their channels (the case names
 * them: sensor units from the producer's channel directory, actuator units from the case).
 * Strings are NUL-terminated UTF-8. Error buffers: the library writes a NUL-terminated message of
 * at most error_size bytes (including the NUL); the server owns the buffer and reports the text.
 * Required: abi_version, init, step, terminate. Optional: save and restore (both or neither). */
#ifndef SWASHPLATE_CONTROLLER_H
#define SWASHPLATE_CONTROLLER_H

/* Bumped on any change of a signature or of the meaning of an argument. */
#define SWASHPLATE_CONTROLLER_ABI_VERSION 1

#ifdef __cplusplus
extern "C" {
#endif

/* Returns the SWASHPLATE_CONTROLLER_ABI_VERSION the library was built against. */
int swashplate_controller_abi_version(void);

/* Creates one controller instance.
 *   sensor_names:   n_sensors channel names "participant.channel", in the order of the sensors
 *                   array passed to step; owned by the server, valid only during this call (copy
 *                   what you keep).
 *   actuator_names: n_actuators channel names, in the order of the actuators array of step; same
 *                   ownership.
 *   config:         the case's configuration string, verbatim (may be empty, never NULL); same
 *                   ownership.
 * Returns an opaque state owned by the library until terminate, or NULL with a message in error
 * on failure (the run then stops). */
void* swashplate_controller_init(const char* const* sensor_names, int n_sensors, const char* const* actuator_names,
                                 int n_actuators, const char* config, char* error, int error_size);

/* One controller sample at time `time` (s): reads n_sensors values from `sensors`, writes
 * n_actuators values to `actuators` (both arrays owned by the server, valid during the call).
 * The server calls it with the sensors of time level n and publishes the actuators as level n's
 * output, held by the structure over the next step. Every actuator must be finite: a NaN or
 * infinity fails the step naming the channel. Returns 0 on success; nonzero with a message in
 * error fails the step (the run stops). */
int swashplate_controller_step(void* state, double time, const double* sensors, double* actuators, char* error,
                               int error_size);

/* Optional state checkpoint. Called with buffer == NULL it returns the number of bytes needed;
 * otherwise it writes at most `size` bytes into the server-owned buffer and returns the number
 * written. Returns a negative value on failure. The bytes are opaque to the server. */
long swashplate_controller_save(void* state, void* buffer, long size);

/* Optional: restores a state written by save of the same library build; `buffer` (size bytes)
 * is owned by the server. Returns 0 on success, nonzero with a message in error otherwise. */
int swashplate_controller_restore(void* state, const void* buffer, long size, char* error, int error_size);

/* Frees the state returned by init. Called once; state is never used afterwards. */
void swashplate_controller_terminate(void* state);

#ifdef __cplusplus
}
#endif

#endif /* SWASHPLATE_CONTROLLER_H */
