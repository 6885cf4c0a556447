//! Numbers in text, for snapshot tests of files whose numbers come from a
//! solve (their last digits move with the solver's path).

/// The line with every number replaced by '#', and the numbers: words that
/// parse as numbers, and numbers after an operator (`c_fmax/2.5e3`); not the
/// digits of names (`ss304`, `f_w_left[1]`, `2D`).
pub fn skeleton(line: &str) -> (String, Vec<f64>) {
    let (mut text, mut numbers, mut run) = (String::new(), Vec::new(), String::new());
    let mut before = ' ';
    let mut flush = |run: &mut String, text: &mut String, before: char, after: char| {
        let number = " /*=(,".contains(before) && !(after.is_alphanumeric() || after == '_') && run.chars().any(|c| c.is_ascii_digit());
        match run.parse::<f64>() {
            Ok(x) if number => {
                numbers.push(x);
                text.push('#');
            }
            _ => text.push_str(run),
        }
        run.clear();
    };
    for c in line.chars() {
        if c.is_ascii_digit() || ".eE+-".contains(c) {
            run.push(c);
        } else {
            flush(&mut run, &mut text, before, c);
            text.push(c);
            before = c;
        }
    }
    flush(&mut run, &mut text, before, ' ');
    (text, numbers)
}
