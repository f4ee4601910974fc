#include "db/fault_vfs.hpp"

#include <sqlite3.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace beamride::db {

namespace {

long g_fail_at = 0;
bool g_ioerr = false;
std::atomic<long> g_count{0};
sqlite3_vfs* g_root = nullptr;
sqlite3_vfs g_vfs;

// Counts one write or sync; true from the Nth on.
bool fail_now() {
  return g_fail_at > 0 && ++g_count >= g_fail_at;
}

// The wrapped file: ours first, the default VFS's file right after it.
struct FaultFile {
  sqlite3_file base;
  sqlite3_file* real;
};
sqlite3_file* real(sqlite3_file* f) {
  return reinterpret_cast<FaultFile*>(f)->real;
}

int x_close(sqlite3_file* f) {
  return real(f)->pMethods->xClose(real(f));
}
int x_read(sqlite3_file* f, void* buf, int n, sqlite3_int64 off) {
  return real(f)->pMethods->xRead(real(f), buf, n, off);
}
int x_write(sqlite3_file* f, const void* buf, int n, sqlite3_int64 off) {
  if (fail_now()) return g_ioerr ? SQLITE_IOERR_WRITE : SQLITE_FULL;
  return real(f)->pMethods->xWrite(real(f), buf, n, off);
}
int x_truncate(sqlite3_file* f, sqlite3_int64 size) {
  return real(f)->pMethods->xTruncate(real(f), size);
}
int x_sync(sqlite3_file* f, int flags) {
  if (fail_now()) return g_ioerr ? SQLITE_IOERR_FSYNC : SQLITE_FULL;
  return real(f)->pMethods->xSync(real(f), flags);
}
int x_file_size(sqlite3_file* f, sqlite3_int64* size) {
  return real(f)->pMethods->xFileSize(real(f), size);
}
int x_lock(sqlite3_file* f, int l) {
  return real(f)->pMethods->xLock(real(f), l);
}
int x_unlock(sqlite3_file* f, int l) {
  return real(f)->pMethods->xUnlock(real(f), l);
}
int x_check_reserved_lock(sqlite3_file* f, int* out) {
  return real(f)->pMethods->xCheckReservedLock(real(f), out);
}
int x_file_control(sqlite3_file* f, int op, void* arg) {
  return real(f)->pMethods->xFileControl(real(f), op, arg);
}
int x_sector_size(sqlite3_file* f) {
  return real(f)->pMethods->xSectorSize(real(f));
}
int x_device_characteristics(sqlite3_file* f) {
  return real(f)->pMethods->xDeviceCharacteristics(real(f));
}
int x_shm_map(sqlite3_file* f, int page, int size, int extend, void volatile** p) {
  return real(f)->pMethods->xShmMap(real(f), page, size, extend, p);
}
int x_shm_lock(sqlite3_file* f, int offset, int n, int flags) {
  return real(f)->pMethods->xShmLock(real(f), offset, n, flags);
}
void x_shm_barrier(sqlite3_file* f) {
  real(f)->pMethods->xShmBarrier(real(f));
}
int x_shm_unmap(sqlite3_file* f, int del) {
  return real(f)->pMethods->xShmUnmap(real(f), del);
}
int x_fetch(sqlite3_file* f, sqlite3_int64 off, int n, void** p) {
  return real(f)->pMethods->xFetch(real(f), off, n, p);
}
int x_unfetch(sqlite3_file* f, sqlite3_int64 off, void* p) {
  return real(f)->pMethods->xUnfetch(real(f), off, p);
}

// Version 3 methods; a file whose default methods are older gets its own version (set per open).
const sqlite3_io_methods kMethods[4] = {
    {},
    {1, x_close, x_read, x_write, x_truncate, x_sync, x_file_size, x_lock, x_unlock, x_check_reserved_lock,
     x_file_control, x_sector_size, x_device_characteristics, nullptr, nullptr, nullptr, nullptr, nullptr,
     nullptr},
    {2, x_close, x_read, x_write, x_truncate, x_sync, x_file_size, x_lock, x_unlock, x_check_reserved_lock,
     x_file_control, x_sector_size, x_device_characteristics, x_shm_map, x_shm_lock, x_shm_barrier,
     x_shm_unmap, nullptr, nullptr},
    {3, x_close, x_read, x_write, x_truncate, x_sync, x_file_size, x_lock, x_unlock, x_check_reserved_lock,
     x_file_control, x_sector_size, x_device_characteristics, x_shm_map, x_shm_lock, x_shm_barrier,
     x_shm_unmap, x_fetch, x_unfetch},
};

int x_open(sqlite3_vfs*, const char* name, sqlite3_file* f, int flags, int* out_flags) {
  auto* ff = reinterpret_cast<FaultFile*>(f);
  ff->real = reinterpret_cast<sqlite3_file*>(ff + 1);
  ff->base.pMethods = nullptr;
  const int rc = g_root->xOpen(g_root, name, ff->real, flags, out_flags);
  if (rc == SQLITE_OK && ff->real->pMethods) {
    const int v = ff->real->pMethods->iVersion;
    ff->base.pMethods = &kMethods[v < 1 ? 1 : v > 3 ? 3 : v];
  }
  return rc;
}
// The rest goes to the default VFS with its own object (it keeps state in pAppData).
int x_delete(sqlite3_vfs*, const char* name, int sync_dir) {
  return g_root->xDelete(g_root, name, sync_dir);
}
int x_access(sqlite3_vfs*, const char* name, int flags, int* out) {
  return g_root->xAccess(g_root, name, flags, out);
}
int x_full_pathname(sqlite3_vfs*, const char* name, int n, char* out) {
  return g_root->xFullPathname(g_root, name, n, out);
}
void* x_dl_open(sqlite3_vfs*, const char* name) {
  return g_root->xDlOpen(g_root, name);
}
void x_dl_error(sqlite3_vfs*, int n, char* msg) {
  g_root->xDlError(g_root, n, msg);
}
void (*x_dl_sym(sqlite3_vfs*, void* h, const char* sym))(void) {
  return g_root->xDlSym(g_root, h, sym);
}
void x_dl_close(sqlite3_vfs*, void* h) {
  g_root->xDlClose(g_root, h);
}
int x_randomness(sqlite3_vfs*, int n, char* out) {
  return g_root->xRandomness(g_root, n, out);
}
int x_sleep(sqlite3_vfs*, int us) {
  return g_root->xSleep(g_root, us);
}
int x_current_time(sqlite3_vfs*, double* t) {
  return g_root->xCurrentTime(g_root, t);
}
int x_get_last_error(sqlite3_vfs*, int n, char* msg) {
  return g_root->xGetLastError(g_root, n, msg);
}
int x_current_time_int64(sqlite3_vfs*, sqlite3_int64* t) {
  return g_root->xCurrentTimeInt64(g_root, t);
}

}  // namespace

void install_fault_vfs_from_environment() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* at = std::getenv("BEAMRIDE_SQLITE_FAIL_AT");
    if (!at || std::strtol(at, nullptr, 10) <= 0) return;
    const char* code = std::getenv("BEAMRIDE_SQLITE_FAIL_CODE");
    g_fail_at = std::strtol(at, nullptr, 10);
    g_ioerr = code && std::strcmp(code, "ioerr") == 0;
    g_root = sqlite3_vfs_find(nullptr);
    if (!g_root) return;
    g_vfs = sqlite3_vfs{};
    g_vfs.iVersion = 2;
    g_vfs.szOsFile = static_cast<int>(sizeof(FaultFile)) + g_root->szOsFile;
    g_vfs.mxPathname = g_root->mxPathname;
    g_vfs.zName = "beamride-fault";
    g_vfs.xOpen = x_open;
    g_vfs.xDelete = x_delete;
    g_vfs.xAccess = x_access;
    g_vfs.xFullPathname = x_full_pathname;
    g_vfs.xDlOpen = x_dl_open;
    g_vfs.xDlError = x_dl_error;
    g_vfs.xDlSym = x_dl_sym;
    g_vfs.xDlClose = x_dl_close;
    g_vfs.xRandomness = x_randomness;
    g_vfs.xSleep = x_sleep;
    g_vfs.xCurrentTime = x_current_time;
    g_vfs.xGetLastError = x_get_last_error;
    g_vfs.xCurrentTimeInt64 = x_current_time_int64;
    sqlite3_vfs_register(&g_vfs, 1);
  });
}

}  // namespace beamride::db
