// Default sanitizer runtime options of the OTSV_SANITIZE builds (cmake/Sanitizers.cmake).
// The runtimes call these weak hooks before reading ASAN_OPTIONS, UBSAN_OPTIONS, LSAN_OPTIONS
// and TSAN_OPTIONS, so the environment still overrides any option here.
//
// halt_on_error: the first report ends the process with a non-zero exit, which fails the test
// (scripts/sanitize also sends every report to a log folder and fails when it is not empty,
// so a report inside a child process whose exit code a test expects non-zero is not lost).
// The suppression files list only reports inside third-party libraries; each entry there
// names the report that needed it.

#define OTSV_SUPP(file) "suppressions=" OTSV_SANITIZER_SUPPRESSIONS_DIR "/" file

extern "C" {

// NOLINTBEGIN(readability-identifier-naming): the names are the runtimes' hooks.
// detect_leaks=0: the leaks LeakSanitizer found were all inside uninstrumented libraries
// (README, "Developers"), whose code has no frame pointers, so their allocation stacks stop
// after two frames (e.g. at libstdc++'s std::string::_M_assign) and cannot be suppressed
// without hiding the same leak in our code. Turn it on for one suite with
// ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 (full stacks, much slower).
const char* __asan_default_options() {
  return "halt_on_error=1:detect_leaks=0:detect_stack_use_after_return=1:check_initialization_order=1";
}

const char* __ubsan_default_options() {
  return "halt_on_error=1:print_stacktrace=1:" OTSV_SUPP("ubsan.supp");
}

// die_after_fork=0: TSan would otherwise end at once a child forked from a multi-threaded
// test that starts threads ("starting new threads after multi-threaded fork is not
// supported"). Such children still died at random ("dup thread with used id"), so the
// recorder's two tests that run a pipeline in a forked child skip under TSan
// (tests/sanitizer_slowdown.h); the option stays for the file-size-limit children.
const char* __tsan_default_options() {
  return "halt_on_error=1:second_deadlock_stack=1:report_signal_unsafe=1:die_after_fork=0:"
         "print_suppressions=0:" OTSV_SUPP("tsan.supp");
}
// NOLINTEND(readability-identifier-naming)

}  // extern "C"
