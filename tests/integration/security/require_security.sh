# Sourced by the security tests: exits 77 (ctest skip) when openssl or the Cyclone DDS security plugins
# (libdds_security_{auth,ac,crypto}.so) are missing.
command -v openssl >/dev/null || { echo "SKIP: openssl not found"; exit 77; }
plugin_found=false
triplet=$(gcc -dumpmachine 2>/dev/null || echo "$(uname -m)-linux-gnu")
if ldconfig -p 2>/dev/null | grep -q "libdds_security_auth.so "; then plugin_found=true; fi
for dir in "/usr/lib/$triplet/libddsc0debian" "/usr/lib/$triplet" /usr/local/lib; do
  [ -f "$dir/libdds_security_auth.so" ] && [ -f "$dir/libdds_security_ac.so" ] &&
    [ -f "$dir/libdds_security_crypto.so" ] && plugin_found=true
done
$plugin_found || { echo "SKIP: Cyclone DDS security plugins (libdds_security_*.so) not found"; exit 77; }
