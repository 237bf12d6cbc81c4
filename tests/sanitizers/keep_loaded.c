/* Preloaded into the sanitizer run only (CMakePresets.json, "sanitize" test preset): a
 * dlclose that keeps the library mapped. Mesa unloads its driver at eglTerminate, after which
 * LeakSanitizer cannot name the module of the driver's leaked allocations ("<unknown
 * module>") and no suppression can match them; kept loaded, they are named and
 * tests/sanitizers/lsan.supp lets exactly those through. */
int dlclose(void* handle) {
  (void)handle;
  return 0;
}
