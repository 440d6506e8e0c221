#ifndef LOCUS_CLIENT_JSON_STRING_H_
#define LOCUS_CLIENT_JSON_STRING_H_

#include <string>
#include <string_view>

namespace locus::client {

// `text` as a JSON string literal, quotes included.
std::string JsonString(std::string_view text);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_JSON_STRING_H_
