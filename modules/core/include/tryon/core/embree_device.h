#pragma once
// One Embree device for the whole process (issue 25). A device owns Embree's
// thread pool set-up and ISA dispatch; creating one per scene or per frame
// cost more than refitting the scene itself. The device is created on first
// use, thread-safely, and never changed afterwards; scenes made on it by
// different threads are independent.
//
// Errors are read back per call with rtcGetDeviceError, which Embree keeps
// per thread, so two threads building scenes at once never see each other's
// errors (no error callback with shared state).
#include <embree3/rtcore.h>

namespace tryon {

/// The process-wide device. Throws SolverError if Embree cannot create one.
RTCDevice shared_embree_device();

/// Throws SolverError naming `step` if the calling thread's last Embree call
/// on `device` failed (and clears that error).
void throw_if_embree_failed(RTCDevice device, const char* step);

}  // namespace tryon
