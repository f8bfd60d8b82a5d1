//! Value parsers for command-line flags: each says what it expected.

pub(crate) fn parse_render_fps(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 240.0 {
        Ok(v)
    } else {
        Err(format!("fps must be more than 0 and at most 240, not {s}"))
    }
}

pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, like 640x480, not `{s}`"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
    };
    match (p(w), p(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!(
            "width and height must be whole numbers from 16 to 8192, not `{s}`"
        )),
    }
}

pub(crate) fn parse_vec3(s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected x,y,z numbers, not `{s}`"))?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("expected three finite numbers x,y,z, not `{s}`")),
    }
}

pub(crate) fn parse_fov(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (1.0..=170.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "the field of view must be from 1 to 170 degrees, not {s}"
        ))
    }
}

pub(crate) fn parse_renderer(s: &str) -> Result<viewer::Renderer, String> {
    s.parse()
}

pub(crate) fn parse_at(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a time in seconds (0 or more), not `{s}`")),
    }
}

pub(crate) fn parse_fps(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 1000.0 {
        Ok(v)
    } else {
        Err(format!("fps must be more than 0 and at most 1000, not {s}"))
    }
}

pub(crate) fn parse_dither(s: &str) -> Result<render::quantize::Dither, String> {
    match s {
        "none" => Ok(render::quantize::Dither::None),
        "ordered" => Ok(render::quantize::Dither::Ordered),
        _ => Err(format!("expected `none` or `ordered`, not `{s}`")),
    }
}

pub(crate) fn parse_png_compression(s: &str) -> Result<render::write::PngCompression, String> {
    render::write::PngCompression::from_name(s).ok_or_else(|| {
        format!(
            "expected {}, not `{s}`",
            render::write::PngCompression::NAMES.join(", ")
        )
    })
}
