# An array of component status reports, published on /diagnostics.
std_msgs/Header header
DiagnosticStatus[] status
