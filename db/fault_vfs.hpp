// A testing seam: an SQLite VFS that wraps the default one and fails writes, as a full disk or a
// failing device does (docs/database.md, "Testing seams").
//
// With BEAMRIDE_SQLITE_FAIL_AT=N in the environment, the Nth xWrite or xSync of the process (counted
// over every database file, journal and WAL, from 1) and every one after it fail with SQLITE_FULL,
// or with SQLITE_IOERR_WRITE / SQLITE_IOERR_FSYNC when BEAMRIDE_SQLITE_FAIL_CODE=ioerr: the disk
// stays full once it is. Unset, the default VFS is left alone and nothing is counted.
#pragma once

namespace beamride::db {

// Registers the failing VFS as the default when the environment asks for it; once per process,
// before the first connection (Connection's constructor calls it).
void install_fault_vfs_from_environment();

}  // namespace beamride::db
