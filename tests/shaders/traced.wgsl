// A post pass with known arithmetic at every pixel, for the debugger's tests (tests/cli/debugger.rs):
// each value below is computed again by the test from the pixel's position.
#import toonbox::post::{previous, post_sampler, previous_here}
#import toonbox::fullscreen::FullscreenVertex

fn twice(x: f32) -> f32 {
    return x * 2.0;
}

@fragment
fn fs_main(in: FullscreenVertex) -> @location(0) vec4<f32> {
    let p = floor(in.clip.xy);
    let a = p.x + p.y * 0.5;
    let sampled = textureSample(previous, post_sampler, in.uv);
    let d = dpdx(in.clip.x);
    var sum = 0.0;
    for (var i = 0u; i < 10u; i++) {
        if i == 4u {
            break;
        }
        sum += f32(i);
    }
    let t1 = twice(a);
    let t2 = twice(t1);
    var side = 0.0;
    if p.x > 50.0 {
        side = 1.0;
    } else {
        side = 2.0;
    }
    var s = 0.0;
    switch i32(p.y) % 3 {
        case 0: {
            s = 10.0;
        }
        case 1: {
            s = 11.0;
        }
        default: {
            s = 12.0;
        }
    }
    let m = mat2x2<f32>(vec2<f32>(1.0, 2.0), vec2<f32>(3.0, 4.0));
    let mv = m * vec2<f32>(1.0, 1.0);
    let prev = previous_here(in.clip.xy);
    var n = 0u;
    loop {
        n += 1u;
        if n >= 1000u {
            break;
        }
    }
    return vec4<f32>(fract(a / 64.0), sum / 10.0, side / 4.0, 1.0) + 0.0 * (t2 + s + mv.x + d + prev.r + sampled.r + f32(n));
}
