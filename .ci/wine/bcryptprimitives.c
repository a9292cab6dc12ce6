/* bcryptprimitives.dll for wine 8.0, which lacks it: Rust's std on Windows imports ProcessPrng
 * from it (Windows 10 and later have it). This one forwards to BCryptGenRandom with the system
 * RNG, which wine has. Only for running our Windows binaries under wine in CI
 * (.ci/platforms.sh); nothing ships it. */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len)
{
    while (len > 0) {
        ULONG chunk = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG) != 0)
            return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
