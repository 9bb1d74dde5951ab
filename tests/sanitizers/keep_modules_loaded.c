/* Preloaded in the ASan run (scripts/test --sanitize address,...): dlclose() keeps every
 * module mapped. Mesa's lavapipe and its LLVM keep allocations reachable from their own
 * globals; when the Vulkan loader dlclose()s them at vkDestroyInstance those pointers are
 * unmapped, and LeakSanitizer would report the blocks as leaks from an "<unknown module>"
 * that no suppression can name. Kept mapped, memory they still reach is not a leak, and
 * anything truly unreachable is still reported. */
int dlclose(void* handle) {
  (void)handle;
  return 0;
}
