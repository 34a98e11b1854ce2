// How the CLI's process allocates. Transparent huge pages for the big arrays: Decoding a 1M-quad mesh touches ~140 MB of
// fresh memory; with 4 KB pages the page faults cost about as much as the decoding (on this VM
// 0.6 s of system time in a 1.4 s decompress). Where the kernel gives huge pages on request
// only (/sys/kernel/mm/transparent_hugepage/enabled = madvise), glibc's malloc asks for them
// when the tunable glibc.malloc.hugetlb=1 is set, which can only be done before the process
// starts: so the CLI re-executes itself once with it. QUADZIP_NO_HUGE_PAGES=1 turns this off;
// a GLIBC_TUNABLES that already names the tunable is respected.
#pragma once

namespace quadzip::cli {

// Returns only if nothing was to be done or the re-exec failed (then everything works as before).
void use_huge_pages(char** argv);

// Freed blocks of up to 32 MB stay in the heap for the next part instead of going back to the
// kernel: a part's arrays (a few hundred KB each, allocated and freed per part on every
// thread) are otherwise mmap'd and faulted in afresh each time, as glibc's dynamic threshold
// only rises once a large block has been freed. Decompressing 1M quads to PLY on 2 threads:
// 174 -> 136 ms (docs/JOURNAL.md, session 20). For decompress only: compress keeps its whole
// mesh anyway, and kept blocks raised its peak by 20 MB for no time.
void keep_freed_blocks();

// All threads allocate from the main heap (glibc's arena_max = 1), for a single file's
// decompression part by part: each decoding thread's per-part arrays are otherwise faulted in
// afresh in an arena of its own, 4 KB pages at a time (glibc's huge-page advice covers the main
// heap only: twice the page faults on two threads), while with one heap a part reuses what the
// last part on any thread freed, and its few allocations per part hardly contend. 1M quads to
// PLY on 2 threads, 12 turns each: 128.7 -> 122.6 ms first quartile, 2/1 0.61 -> 0.59
// (docs/JOURNAL.md, session 24). Not for a folder, whose threads each decode a whole mesh.
// Before any thread starts.
void share_one_heap();

}  // namespace quadzip::cli
