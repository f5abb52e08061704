/* Counts the compressed blocks a process decodes, per file: preloaded
 * (LD_PRELOAD=libdecode_counter.so) into landmesh, it wraps libtiff's
 * TIFFReadEncodedTile and TIFFReadEncodedStrip, which GDAL's GeoTIFF driver
 * calls once per block (tile or strip) it decodes, whatever caches sit
 * above. At exit it writes one JSON line, {"FILE": blocks decoded, ...}, to
 * the path in LANDMESH_DECODE_COUNT_FILE. Used by bench/pipeline_bench.py
 * --count-decodes to compare a run's decodes with the files' block counts.
 * A measuring aid for the benchmark only: it never ships with landmesh. */
#include <dlfcn.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

extern "C" {
typedef struct tiff TIFF;
typedef int64_t tmsize_t;
typedef uint32_t ttile_t;
typedef uint32_t tstrip_t;
const char* TIFFFileName(TIFF*);

enum { kMaxFiles = 4096 };
static struct File {
  char* name;
  long count;
} files[kMaxFiles];
static int nfiles;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

static void count(TIFF* tif) {
  const char* name = TIFFFileName(tif);
  if (!name) name = "?";
  pthread_mutex_lock(&lock);
  int i = 0;
  while (i < nfiles && strcmp(files[i].name, name) != 0) ++i;
  if (i == nfiles && nfiles < kMaxFiles) files[nfiles++].name = strdup(name);
  if (i < nfiles) ++files[i].count;
  pthread_mutex_unlock(&lock);
}

tmsize_t TIFFReadEncodedTile(TIFF* tif, ttile_t tile, void* buf, tmsize_t size) {
  static tmsize_t (*real)(TIFF*, ttile_t, void*, tmsize_t);
  if (!real) real = reinterpret_cast<tmsize_t (*)(TIFF*, ttile_t, void*, tmsize_t)>(dlsym(RTLD_NEXT, "TIFFReadEncodedTile"));
  count(tif);
  return real(tif, tile, buf, size);
}

tmsize_t TIFFReadEncodedStrip(TIFF* tif, tstrip_t strip, void* buf, tmsize_t size) {
  static tmsize_t (*real)(TIFF*, tstrip_t, void*, tmsize_t);
  if (!real) real = reinterpret_cast<tmsize_t (*)(TIFF*, tstrip_t, void*, tmsize_t)>(dlsym(RTLD_NEXT, "TIFFReadEncodedStrip"));
  count(tif);
  return real(tif, strip, buf, size);
}

int TIFFReadFromUserBuffer(TIFF* tif, uint32_t strile, void* in, tmsize_t insize, void* out, tmsize_t outsize) {
  static int (*real)(TIFF*, uint32_t, void*, tmsize_t, void*, tmsize_t);
  if (!real)
    real = reinterpret_cast<int (*)(TIFF*, uint32_t, void*, tmsize_t, void*, tmsize_t)>(
        dlsym(RTLD_NEXT, "TIFFReadFromUserBuffer"));
  count(tif);
  return real(tif, strile, in, insize, out, outsize);
}

__attribute__((destructor)) static void report() {
  const char* path = getenv("LANDMESH_DECODE_COUNT_FILE");
  if (!path) return;
  FILE* f = fopen(path, "w");
  if (!f) return;
  fputc('{', f);
  for (int i = 0; i < nfiles; ++i) fprintf(f, "%s\"%s\":%ld", i ? "," : "", files[i].name, files[i].count);
  fputs("}\n", f);
  fclose(f);
}

}  // extern "C"
