// A helper with an error on line 4.
float helper() {
    float x = 1.0;
    return undefined_name * x;
}
