// What happens when an exception escapes a thread of plant_server that is not the loop's.
#pragma once

#include <atomic>

namespace maglev::plant_server {

/// Makes an exception that escapes one of the process's other threads — in practice a Fast DDS
/// thread: a controller SIGKILLed while it held a lock in the plant's shared memory makes Fast DDS
/// 2.9 throw boost::interprocess "owner died" from its own listener threads, where nothing can
/// catch it — cost that thread instead of the process. std::terminate is replaced by a handler
/// that, on any thread but the loop's, logs one line naming the exception, raises `failed` and
/// parks the thread for good. Whatever that thread did (a reader's deliveries) is lost, which to
/// the loop is a missed command or heartbeat, never a dead guard: it holds, then its guard lands
/// the object (DESIGN.md "Safety"). A few seconds later the handler also raises `land` (the
/// loop's stop request), so the process ends once the object is down. On the loop thread itself the
/// handler aborts as before: the board's watchdog then de-energises the coils. Call once, from
/// the loop thread, before the DDS participant exists.
void install_dds_thread_guard(std::atomic<bool>& land, std::atomic<bool>& failed);

}  // namespace maglev::plant_server
