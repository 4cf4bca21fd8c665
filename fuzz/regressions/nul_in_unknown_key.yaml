# Fuzz regression: a NUL (YAML escape \0) in an unknown key cuts ConfigError::what() short.
scenario: lunar_return
"col\0our": 1
