//! The `nav` command.
fn main() {
    println!("nav: under construction");
}
