#pragma once
// Text helpers shared by the report's HTML and SVG writers: escaping and number formatting.
// Every output is a pure function of the input, so the same data give the same bytes.

#include <string>
#include <string_view>

namespace depthsim::estimators::scoring {

/// `text` with & < > " ' replaced by &amp; &lt; &gt; &quot; &#39;, safe in HTML and SVG text
/// and in double- or single-quoted attribute values.
std::string html_escape(std::string_view text);

/// `value` with `significant` significant digits in fmt's general format ("0.0123", "1.5e+06");
/// "-0" is written "0"; NaN "nan", infinities "inf" / "-inf".
std::string format_number(double value, int significant = 4);

/// `value` with `decimals` digits after the point ("-0.50" for -0.5 and 2), "-0.00" as "0.00".
std::string format_fixed(double value, int decimals);

}  // namespace depthsim::estimators::scoring
