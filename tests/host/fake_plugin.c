/* Stand-ins for libpointanim.so that the host must refuse (tests/host/host_e2e.py
 * plugin_problems): built with FAKE_ABI_VERSION 999 it claims another ABI; with the current
 * version it lacks every other entry point. */
#include <stdint.h>

#include <pointanim/pointanim.h>

#ifndef FAKE_ABI_VERSION
#define FAKE_ABI_VERSION PA_ABI_VERSION
#endif

__attribute__((visibility("default"))) uint32_t pa_abi_version(void) {
  return FAKE_ABI_VERSION;
}
