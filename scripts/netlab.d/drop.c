// tc classifier for scripts/netlab loss: drops DROP_PER_MILLE of every 1000 packets at
// random (netem, which would do this, is missing from the kernel it was written for).
#include <linux/bpf.h>
#include <linux/pkt_cls.h>

static unsigned int (*get_prandom_u32)(void) = (void *)BPF_FUNC_get_prandom_u32;

__attribute__((section("classifier"), used)) int drop(struct __sk_buff *skb) {
  (void)skb;
  return get_prandom_u32() % 1000 < DROP_PER_MILLE ? TC_ACT_SHOT : TC_ACT_OK;
}

char _license[] __attribute__((section("license"), used)) = "GPL";
