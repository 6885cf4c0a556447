//! Where an instance's resources/ folder is: FMI 2 passes a URI
//! (`file:///abs/path`, `file:/abs/path`, `file://host/abs/path` with
//! percent-encoding), FMI 3 a native path.

use std::path::PathBuf;

/// Decodes %XX escapes; malformed escapes are an error.
fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| format!("truncated percent escape at {i} in '{s}'"))?;
            let v = u8::from_str_radix(hex, 16).map_err(|_| format!("bad percent escape '%{hex}' in '{s}'"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("resource location '{s}' does not decode to UTF-8"))
}

/// The folder an FMI 2 `fmuResourceLocation` URI names.
pub fn from_fmi2_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location '{uri}' is not a file: URI"))?;
    // file:///p, file://localhost/p, file:/p
    let path = if let Some(r) = rest.strip_prefix("//") {
        let slash = r.find('/').ok_or_else(|| format!("resource location '{uri}' has no path"))?;
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!("resource location '{uri}' names a remote host '{host}'"));
        }
        &r[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("resource location '{uri}' is not an absolute path"));
    }
    Ok(PathBuf::from(percent_decode(path)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_uri_spellings_and_percent_escapes_decode() {
        assert_eq!(
            from_fmi2_uri("file:///tmp/a%20b/resources").unwrap(),
            PathBuf::from("/tmp/a b/resources")
        );
        assert_eq!(from_fmi2_uri("file:/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(from_fmi2_uri("file://localhost/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert!(from_fmi2_uri("http://example/x").is_err());
        assert!(from_fmi2_uri("file://other/x").is_err());
        assert!(from_fmi2_uri("file:///a%2").is_err());
        assert!(from_fmi2_uri("file:relative").is_err());
    }
}
