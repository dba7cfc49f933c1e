//! The texture-map statements of MTL files (`map_Kd`, `map_Ka`, `map_Ks`, `map_Ns`, `bump` /
//! `map_Bump`, `norm` / `map_Kn`, `map_d`) and their options: `-s`, `-o`, `-clamp` and `-bm` are
//! used; the other options of the MTL specification are skipped with their arguments and
//! reported.

use super::obj_scan::parse_num;
use super::texture::MapKind;
use glam::Vec2;

/// The map kind an MTL keyword names, if it is a supported map statement.
pub(super) fn map_kind(keyword: &str) -> Option<MapKind> {
    Some(match keyword {
        "map_Kd" => MapKind::Diffuse,
        "map_Ka" => MapKind::Ambient,
        "map_Ks" => MapKind::Specular,
        "map_Ns" => MapKind::Shininess,
        "bump" | "map_Bump" | "map_bump" => MapKind::Bump,
        "norm" | "map_Kn" => MapKind::Normal,
        "map_d" => MapKind::Alpha,
        _ => return None,
    })
}

/// One parsed map statement.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MapStatement {
    /// The file named, relative to the MTL file.
    pub file: String,
    pub scale: Vec2,
    pub offset: Vec2,
    pub clamp: bool,
    pub strength: f32,
    /// Options that were skipped, by name.
    pub unsupported: Vec<String>,
}

/// Options of the MTL specification that are not supported, with their number of
/// arguments (`None`: up to three numbers).
const UNSUPPORTED: [(&str, Option<usize>); 9] = [
    ("-blendu", Some(1)),
    ("-blendv", Some(1)),
    ("-cc", Some(1)),
    ("-mm", Some(2)),
    ("-t", None),
    ("-texres", Some(1)),
    ("-imfchan", Some(1)),
    ("-boost", Some(1)),
    ("-type", Some(1)),
];

/// Parses the words after a map keyword: options, then the file name (which may contain
/// spaces).  `Err` says what is wrong (no file, a bad option value).
pub(super) fn parse_map(words: &[&str]) -> Result<MapStatement, String> {
    let mut out = MapStatement {
        file: String::new(),
        scale: Vec2::ONE,
        offset: Vec2::ZERO,
        clamp: false,
        strength: 1.0,
        unsupported: Vec::new(),
    };
    let mut i = 0;
    // Up to `max` numbers from position i on.
    let numbers = |i: &mut usize, max: usize| -> Vec<f32> {
        let mut v = Vec::new();
        while v.len() < max {
            match words.get(*i).and_then(|w| parse_num(w)) {
                Some(x) => {
                    v.push(x);
                    *i += 1;
                }
                None => break,
            }
        }
        v
    };
    while i < words.len() && words[i].starts_with('-') && words[i].len() > 1 {
        let option = words[i];
        i += 1;
        match option {
            "-s" | "-o" => {
                let v = numbers(&mut i, 3);
                if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
                    return Err(format!("`{option}` needs one to three finite numbers"));
                }
                let default = if option == "-s" { 1.0 } else { 0.0 };
                let uv = Vec2::new(v[0], v.get(1).copied().unwrap_or(default));
                if option == "-s" {
                    out.scale = uv;
                } else {
                    out.offset = uv;
                }
            }
            "-clamp" => match words.get(i).copied() {
                Some("on") => {
                    out.clamp = true;
                    i += 1;
                }
                Some("off") => {
                    out.clamp = false;
                    i += 1;
                }
                _ => return Err("`-clamp` needs `on` or `off`".into()),
            },
            "-bm" => match numbers(&mut i, 1).first() {
                Some(&x) if x.is_finite() => out.strength = x,
                _ => return Err("`-bm` needs a finite number".into()),
            },
            _ => {
                match UNSUPPORTED.iter().find(|(name, _)| *name == option) {
                    Some((_, Some(n))) => i = (i + n).min(words.len().saturating_sub(1)),
                    Some((_, None)) => {
                        numbers(&mut i, 3);
                    }
                    None => {}
                }
                out.unsupported.push(option.to_string());
            }
        }
    }
    out.file = words[i.min(words.len())..].join(" ");
    if out.file.is_empty() {
        return Err("no texture file named".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<&str> {
        s.split_whitespace().collect()
    }

    #[test]
    fn options_and_file_names() {
        let m = parse_map(&words("-s 2 3 1 -o 0.5 -clamp on my texture.png")).unwrap();
        assert_eq!(m.file, "my texture.png");
        assert_eq!(
            (m.scale, m.offset, m.clamp),
            (Vec2::new(2.0, 3.0), Vec2::new(0.5, 0.0), true)
        );
        let m = parse_map(&words("-bm 0.25 -blendu off -mm 0 1 -t 1 2 h.tga")).unwrap();
        assert_eq!((m.strength, m.file.as_str()), (0.25, "h.tga"));
        assert_eq!(m.unsupported, vec!["-blendu", "-mm", "-t"]);
        let m = parse_map(&words("-weird a.png")).unwrap();
        assert_eq!((m.unsupported.len(), m.file.as_str()), (1, "a.png"));
        assert!(parse_map(&words("-s")).is_err());
        assert!(parse_map(&words("-clamp maybe a.png")).is_err());
        assert!(parse_map(&words("-bm nan a.png")).is_err());
        assert!(parse_map(&[]).is_err());
        assert_eq!(map_kind("map_Bump"), Some(MapKind::Bump));
        assert_eq!(map_kind("norm"), Some(MapKind::Normal));
        assert_eq!(map_kind("map_d"), Some(MapKind::Alpha));
    }
}
